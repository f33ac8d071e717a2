#!/usr/bin/env python3
"""The run report in a real browser: a short `rekep run` of a task with video, its report.html loaded by headless
Chromium (Debian's `chromium`), and what a person would see checked in the page the browser built:

- no console message from the page (a script error, a failed resource);
- the <video> loaded: the page's script writes data-state="playable" and data-duration once the browser has
  read the file's metadata, and the duration matches the run's simulated time (summary.json's sim_s);
- the plots drawn (five SVG charts, the constraint values and planning time with lines in them) and the stills;
- the same page beside a broken video reports data-state="error" (so the check can fail);
- a screenshot, report.png, written next to the report.

usage: check_in_browser.py REKEP TASK OUT   (exit 0 when every check passes; each failure is printed)
"""
import html.parser
import json
import os
import shutil
import struct
import subprocess
import sys
from pathlib import Path

BUDGET_MS = 20000  # virtual time the page gets to load the video before the DOM is taken


class Page(html.parser.HTMLParser):
    """What the checks read from the DOM Chromium dumps."""

    def __init__(self):
        super().__init__()
        self.video = None
        self.charts = []  # per <svg class="chart">: {"title", "paths" (non-empty d), "points", "text"}
        self.stills = 0
        self._chart = None
        self._in_title = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "video":
            self.video = a
        elif tag == "svg" and a.get("class") == "chart":
            self._chart = {"title": "", "paths": 0, "points": 0, "text": ""}
            self.charts.append(self._chart)
        elif self._chart is not None and tag == "path" and a.get("d", "").startswith("M"):
            self._chart["paths"] += 1
        elif self._chart is not None and tag in ("circle", "rect") and a.get("class") in (None, "bar"):
            self._chart["points"] += tag == "circle"
        elif self._chart is not None and tag == "title" and not self._chart["title"]:
            self._in_title = True
        elif tag == "img" and a.get("src", "").startswith("data:image/jpeg;base64,"):
            self.stills += 1

    def handle_endtag(self, tag):
        if tag == "svg":
            self._chart = None
        self._in_title = False

    def handle_data(self, data):
        if self._chart is not None:
            if self._in_title:
                self._chart["title"] += data
            self._chart["text"] += data


def chromium():
    for name in ("chromium", "chromium-browser"):
        exe = shutil.which(name)
        if exe:
            return exe
    sys.exit("check_in_browser: no chromium on PATH (Debian's package `chromium`: bash scripts/setup.sh installs it)")


def browser(exe, page, *args):
    """Runs headless Chromium on `page` (a file) with `args`; returns (stdout, the page's console messages)."""
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--mute-audio",
           "--enable-logging=stderr", "--v=0", f"--virtual-time-budget={BUDGET_MS}",
           f"--user-data-dir={page.parent / '.chromium-profile'}", *args, page.resolve().as_uri()]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    if p.returncode != 0:
        sys.exit(f"check_in_browser: chromium exited {p.returncode}: {p.stderr[-2000:]}")
    console = [l for l in p.stderr.splitlines() if ":CONSOLE" in l]
    return p.stdout, console


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n":
        return None
    return struct.unpack(">II", head[16:24])


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    rekep, task, out = sys.argv[1], sys.argv[2], Path(sys.argv[3])
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    run = out / "run"
    subprocess.run([rekep, "run", "--task", task, "--video", "--quiet", "--out", str(run)], check=True, timeout=600)
    summary = json.loads((run / "summary.json").read_text())
    exe = chromium()
    failures = []

    def check(ok, what):
        print(("ok    " if ok else "FAIL  ") + what)
        if not ok:
            failures.append(what)

    dom, console = browser(exe, run / "report.html", "--dump-dom")
    page = Page()
    page.feed(dom)
    check(not console, f"no console message from the page {console}")
    video = page.video or {}
    check(video.get("data-state") == "playable", f"the video loaded (data-state {video.get('data-state')!r}, "
          f"codec {summary.get('video', {}).get('codec')!r})")
    duration = float(video.get("data-duration", "0") or 0)
    sim_s = summary["sim_s"]
    check(0.8 * sim_s <= duration <= sim_s + 2, f"video duration {duration:.2f} s against the run's {sim_s:.2f} s "
          "simulated")
    check(len(page.charts) == 5, f"five charts ({len(page.charts)})")
    for chart in page.charts:
        if chart["title"].startswith(("Sub-goal constraint", "Path constraint", "Planning time")):
            check(chart["paths"] > 0 and chart["points"] > 0 and "no data" not in chart["text"],
                  f"chart '{chart['title']}' has lines ({chart['paths']}) and points ({chart['points']})")
    stages = len(summary["stages_visited"])
    check(page.stills >= stages + 1, f"a still as each stage begins and at the end ({page.stills} for {stages} stages)")

    # The same page next to a file that is no video: the check must see it fail.
    broken = out / "broken"
    broken.mkdir()
    shutil.copy(run / "report.html", broken / "report.html")
    (broken / summary["video"]["file"]).write_bytes(b"this is not a video\n" * 64)
    dom, _ = browser(exe, broken / "report.html", "--dump-dom")
    bad = Page()
    bad.feed(dom)
    check((bad.video or {}).get("data-state") == "error", "a broken video is reported as one "
          f"(data-state {(bad.video or {}).get('data-state')!r})")

    shot = run / "report.png"
    browser(exe, run / "report.html", f"--screenshot={shot}", "--window-size=1000,4600", "--hide-scrollbars")
    size = png_size(shot) if shot.exists() else None
    check(size == (1000, 4600), f"screenshot {shot} ({size})")
    shutil.rmtree(run / ".chromium-profile", ignore_errors=True)
    shutil.rmtree(broken / ".chromium-profile", ignore_errors=True)
    if failures:
        print(f"check_in_browser: {len(failures)} check(s) failed; the run folder is {run}")
        return 1
    print(f"check_in_browser: every check passed; the screenshot is {shot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
