#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install what is missing, build, then run `rekep` with the given
# arguments (default: `rekep run`, the pen-in-holder demo, headless, on the cached constraint program).
#   bash scripts/run.sh [rekep arguments...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${REKEP_BUILD_DIR:-$root/build}
bash "$root/scripts/setup.sh" "$build" >&2
if (($# == 0)); then set -- run; fi
exec "$build/src/apps/rekep/rekep" "$@"
