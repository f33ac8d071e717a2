#!/usr/bin/env bash
# Usage: scripts/fuzz.sh SECONDS
# Builds the libFuzzer targets with clang (build-fuzz/, -DREKEP_FUZZ=ON) and runs each for SECONDS, seeded with
# the language corpus (tests/data/lang/corpus). Exits non-zero on a crash, leak, timeout (hang) or OOM.
set -euo pipefail
seconds="${1:?usage: scripts/fuzz.sh SECONDS}"
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$root/build-fuzz"
CXX="${CXX:-clang++-14}"
command -v "$CXX" >/dev/null || CXX=clang++
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$CXX" \
  -DREKEP_FUZZ=ON -DREKEP_BUILD_APPS=OFF -DBUILD_TESTING=OFF >/dev/null
cmake --build "$build" --target fuzz_lang -j"${JOBS:-2}"
status=0
for target in fuzz_lang; do
  corpus="$build/corpus-$target"
  mkdir -p "$corpus"
  cp "$root"/tests/data/lang/corpus/good/* "$root"/tests/data/lang/corpus/bad/* "$corpus"/
  artifacts="$build/artifacts-$target/"
  mkdir -p "$artifacts"
  echo "fuzz: $target for ${seconds}s"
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
