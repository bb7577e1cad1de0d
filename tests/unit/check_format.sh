#!/usr/bin/env bash
# The C++ sources follow .clang-format (Debian 12's clang-format 14).
# Usage: check_format.sh SOURCE_DIR. Prints the files that do not.
set -euo pipefail
cd "$1"
mapfile -t files < <(find common master slave client proto net tests bench fuzz -name '*.cpp' -o -name '*.h' | sort)
bad=()
for f in "${files[@]}"; do
  clang-format --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if ((${#bad[@]})); then
  printf 'not as .clang-format has it (clang-format -i FILE): %s\n' "${bad[@]}"
  exit 1
fi
echo "check_format: ${#files[@]} files as .clang-format has them"
