#!/usr/bin/env bash
# Fails (and lists the files) when any C++ source differs from what .clang-format asks for.
set -euo pipefail
cd -P "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.h' '*.hpp' '*.cpp' '*.inc' 2>/dev/null || find include src test bench -name '*.[ch]pp' -o -name '*.h' -o -name '*.inc')
((${#files[@]})) || exit 0
bad=()
for file in "${files[@]}"; do
  [[ -f "$file" ]] || continue
  clang-format --style=file "$file" | cmp -s - "$file" || bad+=("$file")
done
if ((${#bad[@]})); then
  echo "clang-format would change: ${bad[*]}" >&2
  echo "fix with: clang-format -i --style=file ${bad[*]}" >&2
  exit 1
fi
echo "clang-format: ${#files[@]} files clean"
