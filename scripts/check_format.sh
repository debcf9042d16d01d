#!/usr/bin/env bash
# The format check (a test: tests/CMakeLists.txt): every C++ source of the project (git's tracked and added files,
# or every *.cc/*.h outside build folders when the tree is not a git checkout) laid out as .clang-format says.
# Prints each file clang-format would change and exits 1; --fix rewrites them instead.
#   bash scripts/check_format.sh [--fix] [ROOT]
set -euo pipefail
fix=0
if [ "${1:-}" = --fix ]; then fix=1; shift; fi
ROOT=$(realpath "${1:-$(dirname "$0")/..}")
cd "$ROOT"
CF=$(command -v clang-format || command -v clang-format-14 || true)
if [ -z "$CF" ]; then
  echo "check_format: clang-format is not installed (Debian's clang-format; bash scripts/setup.sh --deps-only)" >&2
  exit 1
fi
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  mapfile -t files < <(git ls-files --cached --others --exclude-standard -- '*.cc' '*.h')
else
  mapfile -t files < <(find . -path './build*' -prune -o \( -name '*.cc' -o -name '*.h' \) -print | sed 's|^\./||' | sort)
fi
bad=0
for f in "${files[@]}"; do
  [ -f "$f" ] || continue
  if [ $fix = 1 ]; then
    "$CF" -i --style=file "$f"
  elif ! "$CF" --style=file "$f" | cmp -s - "$f"; then
    echo "not formatted: $f (bash scripts/check_format.sh --fix)"
    bad=$((bad + 1))
  fi
done
echo "format: ${#files[@]} files, $bad not formatted"
[ $bad = 0 ]
