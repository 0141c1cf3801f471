#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang, ASan + UBSan, in build-fuzz: only the
# libraries they read with), writes their seed corpora from the tree, and runs each target
# for SECONDS (default 30) on its seeds, the saved crash inputs of
# tests/data/fuzz_regressions/<target> and what earlier runs found (build-fuzz/corpus).
# Fails when a target crashes, leaks, hangs (over 10 s on one input) or runs out of memory;
# the input is left in build-fuzz/artifacts/<target>/. fuzz/README.md says more.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]   (targets: scenario run_record slamlab_log mrclam)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
[ $# -gt 0 ] && shift
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(scenario run_record slamlab_log mrclam)
build=build-fuzz

CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSLAMLAB_FUZZ=ON -DSLAMLAB_NATIVE=OFF >/dev/null
cmake --build "$build" -j "$(nproc)"

rm -rf "$build/seeds" "$build/tmp"
mkdir -p "$build/tmp"
"$build/fuzz/slamlab_fuzz_seeds" . "$build/seeds"
# The targets that read files write them here (and a crash may leave them behind).
export TMPDIR=$PWD/$build/tmp
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

failed=()
for t in "${targets[@]}"; do
  corpus=$build/corpus/$t
  artifacts=$build/artifacts/$t
  mkdir -p "$corpus" "$artifacts"
  dirs=("$corpus" "$build/seeds/$t")
  [ -d "tests/data/fuzz_regressions/$t" ] && dirs+=("tests/data/fuzz_regressions/$t")
  log=$build/fuzz-$t.log
  status=0
  "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "${dirs[@]}" >"$log" 2>&1 || status=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  echo "fuzz: $t: ${runs:-?} inputs in ${seconds} s, corpus $(find "$corpus" -type f | wc -l) files," \
       "exit $status"
  if [ "$status" != 0 ]; then
    failed+=("$t")
    grep -E '^(==[0-9]+==ERROR|SUMMARY|.*runtime error|artifact_prefix|Test unit written)' "$log" |
      head -20 >&2 || true
    echo "fuzz: $t failed: the whole output is in $log" >&2
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: failed: ${failed[*]}" >&2
  exit 1
fi
