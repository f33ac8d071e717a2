#!/usr/bin/env bash
# The whole default test suite on a fresh Debian 12 machine: install what is missing, build, run ctest.
#   bash scripts/test.sh            (tests labelled `long` are left out; REKEP_TEST_ALL=1 runs them too)
# With REKEP_SANITIZE=1 it also builds and runs the unit tests under ASan + UBSan in build-asan/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${REKEP_BUILD_DIR:-$root/build}
bash "$root/scripts/setup.sh" "$build"
label_args=(-LE long)
[[ "${REKEP_TEST_ALL:-0}" == 1 ]] && label_args=()
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" "${label_args[@]}"
if [[ "${REKEP_SANITIZE:-0}" == 1 ]]; then
  asan=$root/build-asan
  cmake -S "$root" -B "$asan" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DREKEP_SANITIZE=ON -DREKEP_BUILD_APPS=OFF -DREKEP_BUILD_PYTHON=OFF \
    -DREKEP_WERROR="${REKEP_WERROR:-OFF}" -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null
  cmake --build "$asan" -j "$(nproc)"
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir "$asan" --output-on-failure -j "$(nproc)" -L unit
fi
