#!/usr/bin/env bash
# check_layers.sh: includes only point down (docs/DESIGN.md, "Layering").
#   core -> nothing above; integrands -> core; estimators -> integrands, core;
#   reports -> core; bench and tests -> all.
# Every `#include "DIR/..."` in a .c or .h file under core/, integrands/,
# estimators/ and reports/ is read; DIR must be the file's own layer or one
# below it. An include without a folder ("spec.h") names a file beside the
# includer (or one the build generates there) and stays in its layer. A planted
# upward include in a scratch tree must be caught first, so the check can fail.
# Usage: check_layers.sh SOURCE_ROOT
set -u
root=$1

# allowed LAYER: the folders LAYER's files may include from.
allowed() {
  case $1 in
    core) echo "core" ;;
    integrands) echo "integrands core" ;;
    estimators) echo "estimators integrands core" ;;
    reports) echo "reports core" ;;
  esac
}

# check ROOT: print each upward include as FILE:LINE: LAYER -> DIR; exit status
# 1 when there is one.
check() {
  local tree=$1 bad=0 layer file line dir ok a
  for layer in core integrands estimators reports; do
    [ -d "$tree/$layer" ] || continue
    while IFS=: read -r file line dir; do
      ok=0
      for a in $(allowed "$layer"); do
        [ "$dir" = "$a" ] && ok=1
      done
      if [ $ok = 0 ]; then
        echo "${file#"$tree"/}:$line: $layer -> $dir (an include that points up or sideways)"
        bad=1
      fi
    done < <(grep -rnE --include='*.c' --include='*.h' '^[[:space:]]*#[[:space:]]*include[[:space:]]*"[^"]*/' "$tree/$layer" |
               sed -E 's/^([^:]*):([0-9]+):[[:space:]]*#[[:space:]]*include[[:space:]]*"([^/"]*)\/.*/\1:\2:\3/')
  done
  return $bad
}

scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$scratch/core" "$scratch/reports" "$scratch/estimators"
printf '#include "core/a.h"\n' >"$scratch/reports/ok.c"
printf '#include "integrands/integrand.h"\n#include "core/a.h"\n' >"$scratch/estimators/ok.c"
printf '#include "core/a.h"\n  #  include "estimators/estimators.h"\n' >"$scratch/reports/up.c"
printf '#include "reports/row.h"\n' >"$scratch/core/up.h"
scratch_found=$(check "$scratch")
if [ $? = 0 ] || [ "$(printf '%s\n' "$scratch_found" | grep -c .)" != 2 ] ||
   ! printf '%s\n' "$scratch_found" | grep -q '^reports/up.c:2: reports -> estimators' ||
   ! printf '%s\n' "$scratch_found" | grep -q '^core/up.h:1: core -> reports'; then
  echo "FAIL the checker misses planted upward includes; it found:"
  printf '%s\n' "$scratch_found"
  exit 1
fi
echo "ok   the checker finds the two includes planted in a scratch tree"

includes=$(grep -rhE --include='*.c' --include='*.h' '^[[:space:]]*#[[:space:]]*include[[:space:]]*"[^"]*/' \
             "$root/core" "$root/integrands" "$root/estimators" "$root/reports" | wc -l)
if found=$(check "$root"); then
  echo "ok   $includes includes with a folder in core/, integrands/, estimators/, reports/: none points up"
  exit 0
fi
printf '%s\n' "$found"
echo "FAIL includes that point up (docs/DESIGN.md, \"Layering\")"
exit 1
