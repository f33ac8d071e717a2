#!/usr/bin/env bash
# The installed package as a user sees it (issue 25): installs BUILD_DIR into an empty prefix, builds
# examples/ as a separate CMake project with find_package(rekep) against that prefix, runs the C++ examples
# and the Python examples with PYTHONPATH=<prefix>/lib/python3/dist-packages /usr/bin/python3.
#   bash scripts/check_install.sh [BUILD_DIR] [PREFIX]     (ctest runs it as install_examples)
# PREFIX defaults to a temporary folder, removed afterwards. Every program runs from outside the source tree
# with the prefix's data (REKEP_DATA_DIR=<prefix>/share/rekep for the C++ examples, which do not lie in
# <prefix>/bin; the Python package adds its prefix's share/rekep itself).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
if [[ -n "${2:-}" ]]; then prefix=$2; mkdir -p "$prefix"; else prefix=$(mktemp -d); trap 'rm -rf "$prefix"' EXIT; fi
prefix=$(cd "$prefix" && pwd)
step() { echo "check_install: $*" >&2; }

step "cmake --install $build --prefix $prefix"
cmake --install "$build" --prefix "$prefix" >/dev/null
for f in bin/rekep lib/cmake/rekep/rekepConfig.cmake include/rekep/solve/subgoal.hpp share/rekep/models/panda/arm.xml \
         share/rekep/tasks/pen/task.yaml lib/python3/dist-packages/rekep/__init__.py; do
  [[ -e "$prefix/$f" ]] || { echo "check_install: $prefix/$f was not installed" >&2; exit 1; }
done

step "examples/ against the prefix"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$root/examples" -B "$prefix/examples-build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" "${launcher[@]}" >/dev/null
cmake --build "$prefix/examples-build" -j "$(nproc)" >/dev/null
cd "$prefix"
for ex in check_program solve_subgoal other_robot; do
  step "examples/cpp/$ex"
  REKEP_DATA_DIR="$prefix/share/rekep" "$prefix/examples-build/$ex"
done

site="$prefix/lib/python3/dist-packages"
step "import rekep from $site"
PYTHONPATH="$site" /usr/bin/python3 -c "
import rekep, sys
roots = rekep.data_roots()
want = '$prefix/share/rekep'
sys.exit(0 if want in roots and rekep.__file__.startswith('$site') else 'rekep: %s, data roots %s' % (rekep.__file__, roots))"
for ex in check_program solve_subgoal drive_sim; do
  step "examples/python/$ex.py"
  mkdir -p "$prefix/drive"
  PYTHONPATH="$site" /usr/bin/python3 "$root/examples/python/$ex.py" $([[ $ex == drive_sim ]] && echo "$prefix/drive")
done
step "ok"
