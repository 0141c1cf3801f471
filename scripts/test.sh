#!/usr/bin/env bash
# The whole test suite: set-up (packages, build), the formatting check, the tests of the normal build, the
# install of slamlab::core into a prefix and a small consumer project built against it, then the same tests
# under AddressSanitizer + UndefinedBehaviorSanitizer and 20 s of each fuzz target (scripts/fuzz.sh).
# Usage: scripts/test.sh [--no-sanitize]
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

bash scripts/setup.sh
# Formatting first: a minute's check before twenty minutes of builds.
bash scripts/check_format.sh
ctest --test-dir build --output-on-failure -j "$jobs" --timeout 900

bash scripts/check_install.sh build

if [ "${1:-}" != "--no-sanitize" ]; then
  bash scripts/setup.sh --sanitize
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0"
  ctest --test-dir build-asan --output-on-failure -j "$jobs" --timeout 1800 -LE no_sanitize
  # Each fuzz target briefly (ASan + UBSan too); by hand for longer: fuzz/README.md.
  bash scripts/fuzz.sh 20
fi
