#!/usr/bin/env bash
# test_install.sh: an installed mcvar works without the source tree.
# `meson install --destdir` stages the install; the staged tree is then moved
# to another folder (a relocated install), and its mcvar, run from an empty
# folder with MCVAR_SCENES_DIR unset, must find every built-in scene in its
# own ../share/mcvar/scenes (`mcvar info SCENE`, exit 0). With that folder
# renamed away it must fail (the test could pass by reaching the source or
# build tree's scenes otherwise). The man page must be installed too.
# Usage: test_install.sh MESON BUILD_ROOT PREFIX BINDIR DATADIR MANDIR
set -u
meson=$1 build=$2 prefix=$3 bindir=$4 datadir=$5 mandir=$6
case "${LD_PRELOAD:-}" in
*vgpreload*)
  # Under valgrind (.ci/run traces children) this would check meson's Python
  # interpreter; the installed mcvar's memory is checked by the other tests.
  echo "skip: under valgrind"
  exit 77
  ;;
esac
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0
ok() { echo "ok   $*"; passed=$((passed + 1)); }
bad() { echo "FAIL $*"; failed=$((failed + 1)); }
# an absolute option (outside the prefix) stays as it is
under_prefix() { case "$1" in /*) echo "$1" ;; *) echo "$prefix/$1" ;; esac; }

if "$meson" install -C "$build" --no-rebuild --quiet --destdir "$tmp/stage" >"$tmp/log" 2>&1; then
  ok "meson install --destdir"
else
  bad "meson install --destdir: $(cat "$tmp/log")"
  exit 1
fi
mv "$tmp/stage" "$tmp/moved"
root="$tmp/moved"
mcvar="$root$(under_prefix "$bindir")/mcvar"
scenes="$root$(under_prefix "$datadir")/mcvar/scenes"
man="$root$(under_prefix "$mandir")/man1/mcvar.1"

[ -x "$mcvar" ] && ok "mcvar installed" || bad "no mcvar at $mcvar"
[ -s "$man" ] && ok "man page installed" || bad "no man page at $man"
mkdir "$tmp/elsewhere"
cd "$tmp/elsewhere" || exit 1
run() { env -u MCVAR_SCENES_DIR "$mcvar" "$@"; }
list=$(run list scenes | sed -n 's/^  //p')
[ -n "$list" ] && ok "mcvar list scenes: $(echo $list)" || bad "mcvar list scenes printed no scene"
for scene in $list; do
  [ -f "$scenes/$scene.pbrt" ] || bad "$scene.pbrt not installed in $scenes"
  if run info "$scene" >"$tmp/out" 2>"$tmp/err" && grep -q "^scene: $scene" "$tmp/out"; then
    ok "relocated mcvar info $scene"
  else
    bad "relocated mcvar info $scene: $(cat "$tmp/err")"
  fi
done
mv "$scenes" "$scenes.away"
run info cornell-direct >/dev/null 2>"$tmp/err"
rc=$?
if [ "$rc" = 2 ] && grep -q "cornell-direct.pbrt" "$tmp/err"; then
  ok "without the installed scenes it fails (exit 2): $(head -1 "$tmp/err")"
else
  bad "without the installed scenes: exit $rc: $(cat "$tmp/err")"
fi
echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
