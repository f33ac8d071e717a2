#!/usr/bin/env python3
"""The README's two pictures from one run folder of `rekep run` (with video):

    build/src/apps/rekep/rekep run --out runs/readme
    /usr/bin/python3 tools/make_readme_images.py runs/readme docs/images

writes docs/images/overlay.png (the run's numbered keypoints on the VLM camera, scaled to 640 px wide) and
docs/images/run-strip.png (five frames of video.mp4, evenly spaced from the first to the last, side by side at
320 px wide each). Needs Debian's python3-opencv (a documentation tool only; the project does not use it).
"""
import pathlib
import sys

import cv2
import numpy as np


def main(run_dir: str, out_dir: str, frames: int = 5, width: int = 320) -> None:
    run, out = pathlib.Path(run_dir), pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    overlay = cv2.imread(str(run / "overlay.png"))
    if overlay is None:
        sys.exit(f"make_readme_images: no overlay.png in {run}")
    scale = 640 / overlay.shape[1]
    cv2.imwrite(str(out / "overlay.png"), cv2.resize(overlay, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA))
    video = cv2.VideoCapture(str(run / "video.mp4"))
    count = int(video.get(cv2.CAP_PROP_FRAME_COUNT))
    if count < frames:
        sys.exit(f"make_readme_images: {run / 'video.mp4'} has {count} frames, {frames} wanted")
    picked = []
    for index in np.linspace(0, count - 1, frames).astype(int):
        video.set(cv2.CAP_PROP_POS_FRAMES, int(index))
        ok, frame = video.read()
        if not ok:
            sys.exit(f"make_readme_images: cannot read frame {index} of {run / 'video.mp4'}")
        h = int(frame.shape[0] * width / frame.shape[1])
        picked.append(cv2.resize(frame, (width, h), interpolation=cv2.INTER_AREA))
    cv2.imwrite(str(out / "run-strip.png"), np.hstack(picked))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
