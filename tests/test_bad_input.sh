#!/usr/bin/env bash
# test_bad_input.sh: the bad-input corpus (tests/bad_input/README.md).
#
# Every case must exit 2 (usage or input error), say FILE:LINE:COL: where a
# file is at fault, and leave no output file behind: each runs in a fresh
# empty folder, its -o folder inside it, and no file may appear there (an
# empty folder may: `render` makes its -o folder before it reads -e).
#
# - Scene files: tests/bad_input/scenes/*.pbrt (this corpus) and
#   tests/bad_scenes/*.pbrt (the parser's), each run as `mcvar info FILE` and
#   `mcvar render FILE --spp 1 -m 2 -o DIR`. The first line of each file ends in
#   `expect LINE:COL` (or `expect INCLUDED:LINE:COL` for an error inside an
#   included file, relative to the file's folder); stderr must contain
#   `FILE:LINE:COL: ` exactly. For a PLY mesh the scene reads, `expect
#   PLY:LINE` (stderr has `PLY:LINE: `) or `expect PLY@OFFSET` (stderr has
#   `PLY: byte OFFSET: `, a binary or gzip file).
# - Command lines: tests/bad_input/commands.txt, `PATTERN | ARGUMENTS`.
# - tests/bad_input/known_failures.txt names cases that fail today because of
#   a bug reported elsewhere; they print XFAIL with the reason, and an
#   unexpected pass fails (so that the list is kept short and true).
# Usage: test_bad_input.sh MCVAR BAD_INPUT_DIR BAD_SCENES_DIR BOUNDS_CSV
set -u
set -f # brackets in specs are not globs
mcvar=$1 corpus=$2 parser_corpus=$3 bounds=$4
# each case runs in its own folder: make the program's path absolute
case "$mcvar" in /*) ;; *) mcvar="$(cd "$(dirname "$mcvar")" && pwd)/$(basename "$mcvar")" ;; esac
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0 xfailed=0 cases=0
ok() { echo "ok   $*"; passed=$((passed + 1)); }
bad() { echo "FAIL $*"; failed=$((failed + 1)); }

# The reason a case is a known failure, or nothing.
known_reason() {
  local key=$1
  [ -f "$corpus/known_failures.txt" ] || return 0
  grep -v '^#' "$corpus/known_failures.txt" | awk -F' [|] ' -v k="$key" '$1 == k { print $2 }'
}

# run_case LABEL PATTERN ARGS...: run mcvar ARGS in a fresh folder ($dir,
# prepared by the caller, holds nothing); exit 2, stderr containing PATTERN,
# the folder still empty.
run_case() {
  local label=$1 pattern=$2
  shift 2
  cases=$((cases + 1))
  (cd "$dir" && "$mcvar" "$@" >"$tmp/out" 2>"$tmp/err" </dev/null)
  local rc=$?
  local left
  left=$(cd "$dir" && find . -type f | head -3 | tr '\n' ' ')
  local why=""
  [ "$rc" = 2 ] || why="exit $rc, not 2;"
  grep -qF -- "$pattern" "$tmp/err" || why="$why stderr lacks '$pattern';"
  [ -z "$left" ] || why="$why left $left;"
  local reason
  reason=$(known_reason "$label")
  if [ -z "$why" ] && [ -z "$reason" ]; then
    ok "$label -> 2: $(head -1 "$tmp/err" | cut -c1-160)"
  elif [ -z "$why" ]; then
    bad "$label passes but is listed in known_failures.txt ($reason): remove it there"
  elif [ -n "$reason" ]; then
    echo "XFAIL $label: $why (known: $reason)"
    xfailed=$((xfailed + 1))
  else
    bad "$label: $why stderr: $(head -3 "$tmp/err" | cut -c1-300)"
  fi
}

fresh_dir() {
  dir="$tmp/case$cases"
  mkdir -p "$dir"
}

# A valid sweep for the check and bounds cases.
good="$tmp/good"
if ! "$mcvar" sweep -i poly:k=2 -n 16 -m 4 -t 1 -o "$good" >/dev/null 2>&1 || [ ! -s "$good/sweep.csv" ]; then
  bad "a valid sweep to check against could not be made"
  echo "$passed passed, $failed failed"
  exit 1
fi
sweep="$good/sweep.csv"

# ---- scene files -----------------------------------------------------------
scene_files=0
set +f
for f in "$corpus"/scenes/*.pbrt "$parser_corpus"/*.pbrt; do
  [ -f "$f" ] || continue
  scene_files=$((scene_files + 1))
  # the expectation, from the first line (NULs dropped, for the UTF-16 case)
  expect=$(head -1 "$f" | LC_ALL=C tr -cd '[:print:]' | sed -n 's/.*expect \([^ ]*\)$/\1/p')
  if [ -z "$expect" ]; then
    bad "$f: its first line names no 'expect LINE:COL'"
    continue
  fi
  case "$expect" in
  *.pbrt:* | *.ply:*) want="$(dirname "$f")/$expect: " ;;
  *.ply@* | *.ply.gz@*) want="$(dirname "$f")/${expect%@*}: byte ${expect##*@}: " ;;
  *) want="$f:$expect: " ;;
  esac
  name=${f#"$(dirname "$(dirname "$f")")/"}
  fresh_dir
  run_case "info $name" "$want" info "$f"
  fresh_dir
  run_case "render $name" "$want" render "$f" --spp 1 -m 2 -t 1 -o "$dir/out"
done
set -f

# ---- command lines ----------------------------------------------------------
while IFS= read -r line; do
  case "$line" in '#'* | '') continue ;; esac
  pattern=${line%% | *}
  argtext=${line#* | }
  fresh_dir
  subst() {
    local s=$1
    s=${s//@BAD@/$corpus}
    s=${s//@OUT@/$dir/out}
    s=${s//@BOUNDS@/$bounds}
    s=${s//@SWEEP@/$sweep}
    printf '%s' "$s"
  }
  pattern=$(subst "$pattern")
  read -r -a args <<<"$(subst "$argtext")"
  run_case "mcvar $argtext" "$pattern" "${args[@]}"
done <"$corpus/commands.txt"

if [ "$cases" -ge 40 ] && [ "$scene_files" -ge 40 ]; then
  ok "the corpus has $cases cases ($scene_files scene files, each run by info and render)"
else
  bad "the corpus has only $cases cases ($scene_files scene files); it is meant to hold at least 40"
fi
[ "$xfailed" = 0 ] || echo "($xfailed known failures, listed in $corpus/known_failures.txt)"
echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
