#!/usr/bin/env bash
# Installs the build in $1 into a scratch prefix and builds tests/consumer against it: robot
# software must be able to find_package(slamlab) and link slamlab::core alone.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
log="$prefix/log"
if ! { cmake --install "$build" --prefix "$prefix/usr" &&
       cmake -S tests/consumer -B "$prefix/consumer-build" -G Ninja -DCMAKE_PREFIX_PATH="$prefix/usr" &&
       cmake --build "$prefix/consumer-build"; } > "$log" 2>&1; then
  cat "$log" >&2
  echo "check_install: FAILED to build the consumer against the installed slamlab::core" >&2
  exit 1
fi
"$prefix/consumer-build/consumer"
