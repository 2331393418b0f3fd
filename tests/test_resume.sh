#!/usr/bin/env bash
# test_resume.sh: sweeps lose nothing. A sweep is killed (SIGKILL or
# SIGINT, alternating) at several pseudo-random moments; `mcvar sweep --resume
# DIR` finishes it, and the final sweep.csv equals an uninterrupted run's byte
# for byte once the timing columns are zeroed. The kill moments come from a
# fixed-seed sequence, so the test is repeatable; the waits only choose when
# to kill, they stand in for no work. MCVAR_TEST_SCALE=K (tests/check.h)
# divides the replicates of the sweep by K (at least 4).
# Usage: test_resume.sh MCVAR CSV_UNTIMED [TRIALS]
set -u
mcvar=$1 untimed=$2 trials=${3:-6}
scale=${MCVAR_TEST_SCALE:-1}
case "$scale" in
[1-9] | [1-9][0-9] | [1-9][0-9][0-9] | 1000) ;;
*) echo "MCVAR_TEST_SCALE='$scale': expected a whole number from 1 to 1000" && exit 1 ;;
esac
replicates=$((48 / scale > 4 ? 48 / scale : 4))
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0
ok() { echo "ok   $*"; passed=$((passed + 1)); }
bad() { echo "FAIL $*"; failed=$((failed + 1)); }

args=(-i poly:k=2 -i genz-gaussian:d=2 -i occluders -i phong -i separable -n 64..16384 -m "$replicates" -s 11 -t 2)
start=$(date +%s%N)
"$mcvar" sweep "${args[@]}" -o "$tmp/full" 2>/dev/null || bad "the uninterrupted sweep failed"
full_ms=$((($(date +%s%N) - start) / 1000000))
"$untimed" "$tmp/full/sweep.csv" >"$tmp/full.txt"
echo "# uninterrupted sweep: $(($(wc -l <"$tmp/full.txt") - 1)) cells of $replicates replicates in ${full_ms} ms"

RANDOM=20261212
for trial in $(seq 1 "$trials"); do
  dir="$tmp/run$trial"
  signal=KILL
  [ $((trial % 2)) = 0 ] && signal=INT
  # a moment between 2% and 60% of the uninterrupted run's wall time: its
  # last part writes report.md and the charts, after sweep.csv
  delay_ms=$((full_ms * (2 + RANDOM % 59) / 100))
  "$mcvar" sweep "${args[@]}" -o "$dir" 2>/dev/null &
  pid=$!
  sleep "$(printf '%d.%03d' $((delay_ms / 1000)) $((delay_ms % 1000)))"
  kill -s "$signal" "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  journaled=0
  [ -f "$dir/sweep.journal" ] && journaled=$(($(wc -l <"$dir/sweep.journal") - 1))
  if [ ! -e "$dir/sweep.args" ] && [ ! -e "$dir/sweep.csv" ]; then
    # the signal landed before the sweep had bound its cells and written
    # sweep.args (a slow start: under valgrind on a loaded machine, about a
    # second): no cell was run, so nothing is lost; resume must say so, exit 2
    "$mcvar" sweep --resume "$dir" 2>"$tmp/err"
    rc=$?
    if [ "$rc" = 2 ] && [ ! -e "$dir/sweep.journal" ] && ! ls "$dir"/*.tmp-* >/dev/null 2>&1; then
      ok "trial $trial: SIG$signal after ${delay_ms} ms, before sweep.args: resume refused (exit 2), nothing left"
    else
      bad "trial $trial: SIG$signal after ${delay_ms} ms, before sweep.args: resume rc=$rc: $(cat "$tmp/err")"
    fi
    continue
  fi
  if [ -e "$dir/sweep.csv" ]; then
    # the sweep finished before the signal landed: nothing to resume
    cmp -s "$tmp/full.txt" <("$untimed" "$dir/sweep.csv") && ok "trial $trial: finished before SIG$signal" || bad "trial $trial: finished but differs"
    continue
  fi
  if ls "$dir"/sweep.csv.tmp-* >/dev/null 2>&1; then
    bad "trial $trial: a partial sweep.csv temp file was left behind"
  fi
  "$mcvar" sweep --resume "$dir" 2>"$tmp/err"
  rc=$?
  if [ "$rc" = 0 ] && cmp -s "$tmp/full.txt" <("$untimed" "$dir/sweep.csv"); then
    ok "trial $trial: SIG$signal after ${delay_ms} ms ($journaled cells journaled), resumed: identical"
  else
    bad "trial $trial: SIG$signal after ${delay_ms} ms, resume rc=$rc: $(cat "$tmp/err")"
  fi
  [ -e "$dir/sweep.journal" ] && bad "trial $trial: the journal was not removed after success"
done
"$mcvar" sweep --resume "$tmp/nothing-here" 2>"$tmp/err"
rc=$?
[ "$rc" = 2 ] && ok "resume without a journal: exit 2: $(head -1 "$tmp/err")" || bad "resume without a journal: rc $rc"
echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
