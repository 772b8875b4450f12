#!/usr/bin/env bash
# Fails when a C++ file of the project differs from .clang-format's style, and names the files and lines.
# Usage: scripts/format_check.sh [files...]   (default: every tracked .cpp/.hpp/.h outside fuzz/corpus/)
# To fix: clang-format -i FILE...
set -euo pipefail
cd "$(dirname "$0")/.."
format=${CLANG_FORMAT:-clang-format}
command -v "$format" >/dev/null || { echo "format_check: $format is not installed (apt-get install clang-format)" >&2; exit 2; }
if [[ $# -gt 0 ]]; then
  files=("$@")
elif git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' | grep -v '^fuzz/corpus/')
else
  mapfile -t files < <(find . -path ./build -prune -o -path ./fuzz/corpus -prune -o \
    \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' \) -type f -print | sed 's|^\./||' | sort)
fi
[[ ${#files[@]} -gt 0 ]] || { echo "format_check: no C++ files found" >&2; exit 2; }
"$format" --dry-run -Werror --style=file "${files[@]}"
echo "format_check: ${#files[@]} files match .clang-format"
