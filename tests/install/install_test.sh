#!/usr/bin/env bash
# The install test (CTest "Install", label install): `cmake --install` of the built tree into a
# temporary prefix, then the installed programs started from elsewhere, with the source and build
# trees hidden where the machine allows it (a private mount namespace), and the installed files
# checked: desktop entry, AppStream metainfo, icons, man pages, presets, scenarios, lessons.
# It builds nothing: run it after the build (scripts/test does).
#
#   install_test.sh BUILD_DIR SOURCE_DIR HAS_STUDIO(ON|OFF) APP_ID
set -euo pipefail
build=$1 src=$2 has_studio=$3 app_id=$4
passed=0 failed=0
ok() { echo "ok: $*"; passed=$((passed + 1)); }
bad() { echo "FAILED: $*"; failed=$((failed + 1)); }
check() { # check DESCRIPTION COMMAND...
  local what=$1
  shift
  if "$@"; then ok "$what"; else bad "$what"; fi
}

is_png() { # is_png FILE WIDTH HEIGHT: the PNG signature, then IHDR's big-endian width and height
  [ -s "$1" ] && [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] &&
    [ "$(od -An -tu4 --endian=big -j16 -N8 "$1" | tr -s ' ' | sed 's/^ //')" = "$2 $3" ]
}

tmp=$(mktemp -d "${TMPDIR:-/tmp}/fivebar-install.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
mkdir -p "$tmp/cwd" "$tmp/xdg/data" "$tmp/xdg/config" "$tmp/xdg/cache" "$tmp/xdg/runtime"
chmod 700 "$tmp/xdg/runtime"
export HOME=$tmp/home XDG_DATA_HOME=$tmp/xdg/data XDG_CONFIG_HOME=$tmp/xdg/config
export XDG_CACHE_HOME=$tmp/xdg/cache XDG_RUNTIME_DIR=$tmp/xdg/runtime
mkdir -p "$HOME"

if ! cmake --install "$build" --prefix "$prefix" >"$tmp/install.log" 2>&1; then
  cat "$tmp/install.log"
  echo "FAILED: cmake --install $build --prefix $prefix (build first: cmake --build $build)"
  exit 1
fi
ok "cmake --install into $prefix ($(wc -l <"$tmp/install.log") lines)"

# --- The files ---------------------------------------------------------------------------------
share=$prefix/share
programs=(fivebar fivebar-controller)
[ "$has_studio" = ON ] && programs+=(fivebar-studio)
for p in "${programs[@]}"; do
  check "bin/$p is an executable" test -x "$prefix/bin/$p"
  check "man page $p.1.gz is gzip with a .TH FIVEBAR header" \
    bash -c "gzip -t '$share/man/man1/$p.1.gz' && zcat '$share/man/man1/$p.1.gz' | grep -q '^\.TH ${p^^} \"1\"'"
done
check "fivebar.1 documents every command (COMMANDS, .SS run)" \
  bash -c "zcat '$share/man/man1/fivebar.1.gz' | grep -q '^\.SS run'"
for p in "${programs[@]}"; do
  check "bin/$p has no RPATH/RUNPATH into the build tree" \
    bash -c "! readelf -d '$prefix/bin/$p' | grep -E 'R(UN)?PATH' | grep -qF '$build'"
done
desktop=$share/applications/$app_id.desktop
metainfo=$share/metainfo/$app_id.metainfo.xml
check "desktop entry $app_id.desktop" test -s "$desktop"
check "desktop entry starts fivebar-studio, with the icon $app_id" \
  bash -c "grep -qx 'Exec=fivebar-studio %f' '$desktop' && grep -qx 'Icon=$app_id' '$desktop'"
check "metainfo $app_id.metainfo.xml names the id and the desktop entry" \
  bash -c "grep -q '<id>$app_id</id>' '$metainfo' && grep -q '>$app_id.desktop</launchable>' '$metainfo'"
check "scalable icon $app_id.svg" \
  bash -c "cmp -s '$share/icons/hicolor/scalable/apps/$app_id.svg' '$src/resources/icons/fivebar-studio.svg'"
for n in 16 32 48 64 128 256; do
  png=$share/icons/hicolor/${n}x$n/apps/$app_id.png
  check "icon ${n}x$n is a ${n}x$n PNG" is_png "$png" "$n" "$n"
done
check "share/fivebar/params/default.json as shipped" \
  cmp -s "$share/fivebar/params/default.json" "$src/resources/params/default.json"
for f in "$src"/resources/scenarios/*.json; do
  check "scenario $(basename "$f")" cmp -s "$share/fivebar/scenarios/$(basename "$f")" "$f"
done
check "share/fivebar/lessons/ exists" test -d "$share/fivebar/lessons"
shopt -s nullglob
lessons=("$src"/resources/lessons/*.json)
for f in "${lessons[@]}"; do
  check "lesson $(basename "$f")" cmp -s "$share/fivebar/lessons/$(basename "$f")" "$f"
done
check "README.md and docs/ under share/doc/fivebar-studio" \
  test -s "$share/doc/fivebar-studio/README.md" -a -s "$share/doc/fivebar-studio/docs/parameters.md"

# --- The installed programs, away from the trees -----------------------------------------------
# In a private mount namespace the source and build trees are covered by empty tmpfs mounts, so
# that a program reaching into them fails; where the machine does not allow it (no
# CAP_SYS_ADMIN), the programs still run from another directory with the checks above on RPATH.
hide=()
for d in "$build" "$src"; do # deeper first: the build tree is often inside the source tree
  case "$prefix/" in "$d"/*) continue ;; esac # never cover the prefix itself
  hide+=("$d")
done
run_hidden() { # run_hidden COMMAND... (in $tmp/cwd)
  if [ -n "${hidden:-}" ]; then
    unshare --mount --fork bash -c '
      for d in "${@:1:$0}"; do mount -t tmpfs -o size=1m fivebar-hidden "$d" || exit 97; done
      shift "$0"; cd "$TMPCWD" && exec "$@"' "${#hide[@]}" "${hide[@]}" "$@"
  else
    (cd "$tmp/cwd" && "$@")
  fi
}
export TMPCWD=$tmp/cwd
hidden=1
if run_hidden test ! -e "$src/CMakeLists.txt" 2>/dev/null; then
  ok "source and build trees hidden for the runs below (private mount namespace)"
else
  hidden=
  echo "note: cannot hide the trees here (unshare/mount not permitted); running from $tmp/cwd"
fi

bin=$prefix/bin
run_in() { # run_in OUTFILE COMMAND...: stdout to OUTFILE, stderr shown on failure
  local out=$1 rc=0
  shift
  run_hidden "$@" >"$out" 2>"$out.err" || rc=$?
  [ "$rc" -eq 0 ] && return 0
  echo "  exit $rc of $*:"
  sed 's/^/  /' "$out.err"
  return 1
}
check "fivebar --help" run_in "$tmp/h" "$bin/fivebar" --help
check "fivebar --help lists the commands" grep -q '^  compare ' "$tmp/h"
check "fivebar --version" run_in "$tmp/v" "$bin/fivebar" --version
check "fivebar --version prints \"fivebar X.Y.Z\"" grep -Eqx 'fivebar [0-9]+\.[0-9]+\.[0-9]+' "$tmp/v"
check "fivebar-controller --help" run_in "$tmp/ch" "$bin/fivebar-controller" --help
check "fivebar-controller --help names --listen" grep -q -- '--listen' "$tmp/ch"
check "fivebar-controller --version" run_in "$tmp/cv" "$bin/fivebar-controller" --version
check "fivebar-controller --version prints \"fivebar-controller X.Y.Z\"" \
  grep -Eqx 'fivebar-controller [0-9]+\.[0-9]+\.[0-9]+' "$tmp/cv"
for f in "$share"/fivebar/presets/*.json; do
  name=$(basename "$f" .json)
  check "installed preset $name.json is \`fivebar params --preset $name\`" \
    run_in "$tmp/preset" "$bin/fivebar" params --preset "$name"
  check "  ... the same bytes" cmp -s "$tmp/preset" "$f"
  check "installed preset $name.json reads back as a parameter set" \
    run_in "$tmp/preset" "$bin/fivebar" params --params "$f"
  check "  ... unchanged" cmp -s "$tmp/preset" "$f"
done
check "presets installed: paper, mild, severe at least" \
  test -s "$share/fivebar/presets/paper.json" -a -s "$share/fivebar/presets/mild.json" \
  -a -s "$share/fivebar/presets/severe.json"
# The C export embeds resources/export/fivebar_aw_reference.c at build time: no file is read.
check "fivebar export --format c (the embedded reference implementation)" \
  run_in "$tmp/export.log" "$bin/fivebar" export --format c --out "$tmp/cwd/fivebar_aw.h"
check "the exported header holds the reference step function" \
  grep -q 'fivebar_aw_init' "$tmp/cwd/fivebar_aw.h"
check "fivebar run of the installed arc-demo scenario with the installed default set" \
  run_in "$tmp/run.log" "$bin/fivebar" run --params "$share/fivebar/params/default.json" \
  --scenario "$share/fivebar/scenarios/arc-demo.json" --mode awca --plant ideal \
  --metrics "$tmp/cwd/m.json"
check "its metrics JSON" grep -q '"d_max"' "$tmp/cwd/m.json"
if [ "$has_studio" = ON ]; then
  export QT_QPA_PLATFORM=offscreen
  check "fivebar-studio --version" run_in "$tmp/sv" "$bin/fivebar-studio" --version
  check "fivebar-studio --screenshot s.png --size 800x600" \
    run_in "$tmp/shot.log" "$bin/fivebar-studio" --screenshot "$tmp/cwd/s.png" --size 800x600
  # The window is rendered at least at its minimum size, which can exceed the asked 800x600 (the
  # one-column layout needs 957 px today; the studio says so on stderr): a PNG of any size is
  # accepted, and its size shown.
  size=$(od -An -tu4 --endian=big -j16 -N8 "$tmp/cwd/s.png" 2>/dev/null | tr -s ' ' | sed 's/^ //')
  check "the screenshot is a non-empty PNG (${size/ /x})" \
    is_png "$tmp/cwd/s.png" "${size%% *}" "${size##* }"
fi

# --- Validators (Debian packages desktop-file-utils and appstream, scripts/setup) --------------
if command -v desktop-file-validate >/dev/null; then
  check "desktop-file-validate $app_id.desktop" desktop-file-validate "$desktop"
else
  echo "note: desktop-file-validate not installed (desktop-file-utils): not run"
fi
if command -v appstreamcli >/dev/null; then
  check "appstreamcli validate --no-net $app_id.metainfo.xml" \
    appstreamcli validate --no-net --no-color "$metainfo"
else
  echo "note: appstreamcli not installed (appstream): not run"
fi

echo "install: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
