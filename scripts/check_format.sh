#!/usr/bin/env bash
# Fails when a C++ file of the tree differs from what clang-format (Debian's, with the
# .clang-format at the root) makes of it. Fix with: scripts/check_format.sh --fix
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
  exit 0
fi
if ! clang-format --dry-run -Werror "${files[@]}" 2>/tmp/slamlab-format.$$; then
  grep 'error:' /tmp/slamlab-format.$$ | cut -d: -f1 | sort -u | sed 's/^/not formatted: /' >&2
  rm -f /tmp/slamlab-format.$$
  echo "check_format: run scripts/check_format.sh --fix (clang-format $(clang-format --version | grep -o '[0-9][0-9.]*' | head -1))" >&2
  exit 1
fi
rm -f /tmp/slamlab-format.$$
echo "check_format: ${#files[@]} files formatted"
