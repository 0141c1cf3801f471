#!/usr/bin/env bash
# Writes the reference results of tests/data/golden/cases.txt with the slamlab given (the
# build of the commit whose results are the reference). Rerun only when a change of the
# results is intended, and say so in the commit.
# Usage: scripts/make_golden.sh [path/to/slamlab]
set -euo pipefail
cd "$(dirname "$0")/.."
exe=$(realpath "${1:-build/slamlab}")
golden=tests/data/golden
src=$PWD
if [ ! -f "$golden/seed-slam.log" ]; then
  tmp=$(mktemp -d)
  "$exe" run scenarios/seed-slam.json --no-frames --progress never --out "$tmp" \
    --save-log "$golden/seed-slam.log" >/dev/null
  rm -rf "$tmp"
fi
grep -v '^#' "$golden/cases.txt" | while read -r name args; do
  [ -n "$name" ] || continue
  args=${args//\{src\}/$src}
  args=${args//\{golden\}/$src/$golden}
  tmp=$(mktemp -d)
  # shellcheck disable=SC2086
  "$exe" $args --no-frames --progress never --out "$tmp" >/dev/null
  mkdir -p "$golden/$name"
  cp "$tmp/landmarks.csv" "$tmp/trajectory.csv" "$golden/$name/"
  # The measured runtime is the one value that differs between equal runs; the source
  # tree's place is written as {src}.
  sed -E -e 's/"runtime_us_per_step": [^,]*(,?)$/"runtime_us_per_step": null\1/' \
    -e "s#$src#{src}#g" "$tmp/metrics.json" \
    > "$golden/$name/metrics.json"
  rm -rf "$tmp"
  echo "golden: $name"
done
