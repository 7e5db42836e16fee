#!/usr/bin/env bash
# The core's layers, checked the way the build enforces them (core/CMakeLists.txt): a layer sees
# its own headers and those of the layers below it, through per-layer include stages, and no
# others. For every pair of layers this preprocesses a one-line probe that includes a header of
# the other layer with only the first layer's stages on the include path: it must resolve when
# the other layer is below (or the same), and fail with "No such file" when it is above.
#   check_layers.sh CXX STAGE_DIR SOURCE_DIR [-I third-party dirs...]
set -u
cxx=$1 stage=$2 src=$3
shift 3
extra=("$@")
# Each layer and the layers it may include (itself and everything below it).
declare -A below=(
  [common]="common"
  [model]="model common"
  [params]="params model common"
  [control]="control params model common"
  [analysis]="analysis control params model common"
  [sim]="sim control params model common"
  [io]="io sim analysis control params model common"
  [tune]="tune io sim analysis control params model common"
  [lesson]="lesson tune io sim analysis control params model common"
  [link]="link common"
)
layers=(common model params control analysis sim io tune lesson link)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0 checked=0
for low in "${layers[@]}"; do
  inc=()
  for l in ${below[$low]}; do inc+=("-I$stage/$l"); done
  for high in "${layers[@]}"; do
    header=$(cd "$src/core/$high" && ls *.hpp 2>/dev/null | head -n 1)
    [ -n "$header" ] || continue
    printf '#include "core/%s/%s"\n' "$high" "$header" > "$tmp/probe.cpp"
    allowed=0
    for l in ${below[$low]}; do [ "$l" = "$high" ] && allowed=1; done
    checked=$((checked + 1))
    if "$cxx" -std=c++20 -E "${inc[@]}" "${extra[@]}" "$tmp/probe.cpp" -o /dev/null 2> "$tmp/err"; then
      if [ $allowed -eq 0 ]; then
        echo "LAYERING BROKEN: core/$low can include core/$high/$header (a layer above it)"
        fail=1
      fi
    else
      if [ $allowed -eq 1 ]; then
        echo "core/$low cannot include core/$high/$header, which it may:"; cat "$tmp/err"; fail=1
      elif ! grep -q "No such file" "$tmp/err"; then
        echo "core/$low including core/$high/$header failed for another reason:"; cat "$tmp/err"; fail=1
      fi
    fi
  done
done
# No source may step around the stages with a relative path into another layer.
if grep -rnE '#include +"\.\./' "$src/core" ; then
  echo "LAYERING BROKEN: a relative include leaves its layer's folder"; fail=1
fi
echo "$checked layer pairs checked"
exit $fail
