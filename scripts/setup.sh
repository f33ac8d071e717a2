#!/usr/bin/env bash
# Installs the Debian packages the project needs (skipping those already there), then configures and builds.
#   bash scripts/setup.sh [--no-build] [BUILD_DIR]
# Environment: REKEP_BUILD_TYPE (default Release), REKEP_WERROR=ON to turn warnings into errors (CI sets it).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build_dir=""
do_build=1
for arg in "$@"; do
  case "$arg" in
    --no-build) do_build=0 ;;
    -h|--help) sed -n 2,4p "$0"; exit 0 ;;
    *) build_dir=$arg ;;
  esac
done
build_dir=${build_dir:-$root/build}

mapfile -t wanted < <(sed -e 's/#.*//' -e 's/[[:space:]]//g' "$root/scripts/packages.txt" | grep -v '^$')
missing=()
for p in "${wanted[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  if [[ $(id -u) -ne 0 ]]; then
    echo "setup: these Debian packages are missing and installing them needs root:" >&2
    echo "  ${missing[*]}" >&2
    echo "setup: run as root, or: sudo apt-get install -y --no-install-recommends ${missing[*]}" >&2
    exit 1
  fi
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#wanted[@]} Debian packages present" >&2
fi

((do_build)) || exit 0
# /usr/bin/python3 (Debian's, with numpy) is pinned: a pyenv python3 may come first on PATH.
cmake -S "$root" -B "$build_dir" -G Ninja \
  -DCMAKE_BUILD_TYPE="${REKEP_BUILD_TYPE:-Release}" \
  -DREKEP_WERROR="${REKEP_WERROR:-OFF}" \
  -DPython3_EXECUTABLE=/usr/bin/python3 -DPython_EXECUTABLE=/usr/bin/python3 >/dev/null
cmake --build "$build_dir" -j "$(nproc)"
