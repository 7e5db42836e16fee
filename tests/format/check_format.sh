#!/usr/bin/env bash
# The repository's C++ follows .clang-format: every tracked .cpp/.hpp/.h is left unchanged by
# clang-format. On failure it names the files; `scripts/format` rewrites them.
#   check_format.sh SOURCE_DIR
set -u
src=$1
cf=$(command -v clang-format || command -v clang-format-14) || { echo "clang-format is not installed (scripts/setup installs it)"; exit 1; }
cd "$src" || exit 1
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files -co --exclude-standard '*.cpp' '*.hpp' '*.h' | grep -v '^resources/')
else
  mapfile -t files < <(find core ui app tests bench -name '*.cpp' -o -name '*.hpp' -o -name '*.h')
fi
bad=()
for f in "${files[@]}"; do
  [ -f "$f" ] || continue
  "$cf" --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -gt 0 ]; then
  echo "${#bad[@]} of ${#files[@]} files differ from .clang-format (run scripts/format):"
  printf '  %s\n' "${bad[@]}"
  exit 1
fi
echo "${#files[@]} files follow .clang-format"
