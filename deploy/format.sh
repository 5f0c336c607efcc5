#!/usr/bin/env bash
# clang-format-14 (the repository's .clang-format) over every C++ file git tracks.
# usage: deploy/format.sh [--check]
#   --check  change nothing: name each file that differs from its formatted self, exit 1 if any
#            (deploy/test.sh runs this before it builds)
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format-14 > /dev/null || { echo "format: clang-format-14 not found (deploy/setup.sh installs it)"; exit 1; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.cc' '*.cxx')
if [ "${1:-}" = --check ]; then
  # one clang-format for every file; each violation is a line "FILE:LINE:COL: error: ..."
  mapfile -t bad < <(clang-format-14 --dry-run -Werror "${files[@]}" 2>&1 |
    sed -nE 's/^([^:]+):[0-9]+:[0-9]+: error: .*/\1/p' | sort -u)
  if [ ${#bad[@]} -gt 0 ]; then
    echo "format: ${#bad[@]} of ${#files[@]} files are not clang-formatted (deploy/format.sh formats them):"
    printf '  %s\n' "${bad[@]}"
    for f in "${bad[@]:0:3}"; do clang-format-14 --dry-run "$f" 2>&1 | head -6; done
    exit 1
  fi
  echo "format: ${#files[@]} files clang-formatted"
else
  clang-format-14 -i "${files[@]}"
  echo "format: ${#files[@]} files formatted"
fi
