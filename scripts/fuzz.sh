#!/usr/bin/env bash
# Usage: scripts/fuzz.sh SECONDS [TARGET ...]
# Builds the libFuzzer targets with clang (build-fuzz/, -DREKEP_FUZZ=ON) and runs each (default: all) for SECONDS,
# seeded with inputs of its kind from the repository (tests/data/fuzz/README.md). Exits non-zero on a crash,
# leak, timeout (hang) or OOM; the input that did it is left in build-fuzz/artifacts-TARGET/.
set -euo pipefail
seconds="${1:?usage: scripts/fuzz.sh SECONDS [TARGET ...]}"
shift
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$root/build-fuzz"
all=(fuzz_lang fuzz_folder fuzz_inputs fuzz_config fuzz_task fuzz_vlm)
targets=("${@:-${all[@]}}")
CXX="${CXX:-clang++-14}"
command -v "$CXX" >/dev/null || CXX=clang++
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$CXX" \
  -DREKEP_FUZZ=ON -DREKEP_BUILD_APPS=OFF -DBUILD_TESTING=OFF >/dev/null
cmake --build "$build" --target "${targets[@]}" -j"${JOBS:-2}"

seeds() {  # the repository's inputs of the target's kind
  case "$1" in
    fuzz_lang) echo "$root"/tests/data/lang/corpus/good/* "$root"/tests/data/lang/corpus/bad/* ;;
    fuzz_folder) echo "$root"/tests/data/fuzz/folder/* ;;
    fuzz_inputs) echo "$root"/tests/data/lang/pen_inputs.json ;;
    fuzz_config) echo "$root"/configs/*.yaml ;;
    fuzz_task) echo "$root"/tasks/*/task.yaml ;;
    fuzz_vlm) echo "$root"/tests/data/fuzz/vlm/* "$root"/tasks/*/program.md ;;
    *) echo "fuzz: unknown target $1 (known: ${all[*]})" >&2; exit 2 ;;
  esac
}

status=0
for target in "${targets[@]}"; do
  corpus="$build/corpus-$target"
  mkdir -p "$corpus"
  n=0
  for f in $(seeds "$target"); do cp "$f" "$corpus/seed-$n-$(basename "$f")"; n=$((n + 1)); done
  artifacts="$build/artifacts-$target/"
  mkdir -p "$artifacts"
  echo "fuzz: $target for ${seconds}s ($n seeds)"
  if ! ASAN_OPTIONS=detect_leaks=1 "$build/fuzz/$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
       -max_len=8192 -print_final_stats=1 -artifact_prefix="$artifacts" "$corpus" 2>"$build/$target.log"; then
    echo "fuzz: $target FAILED (see $build/$target.log, inputs in $artifacts)"
    tail -40 "$build/$target.log"
    status=1
  else
    grep -E "stat::number_of_executed_units|cov:" "$build/$target.log" | tail -2 || true
  fi
done
exit $status
