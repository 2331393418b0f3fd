#!/bin/sh
# variance_bounds.sh: the CI gate. `mcvar sweep --quick` on this build must hold
# every bound of reports/bounds/quick.csv under `mcvar check` (chi-square
# variance bounds and bias t-tests, Sidak over all rows at family-wise 0.01,
# nonfinite == 0; reports/check.c gives the levels and the power). Also the
# command's exits: 1 with the failing rows printed for bounds that cannot hold,
# 2 with FILE:LINE:COL for a bounds file that names an unknown integrand.
# Usage: variance_bounds.sh BOUNDS.csv, with the mcvar binary in $MCVAR.
set -u
bounds=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0
if "$MCVAR" sweep --quick -o "$tmp/quick" >"$tmp/sweep.log" 2>&1; then
  echo "ok   mcvar sweep --quick -o DIR"
  passed=$((passed + 1))
else
  echo "FAIL mcvar sweep --quick -o DIR:"
  cat "$tmp/sweep.log"
  failed=$((failed + 1))
fi
"$MCVAR" check --bounds "$bounds" "$tmp/quick/sweep.csv"
rc=$?
if [ "$rc" = 0 ]; then
  echo "ok   mcvar check --bounds $bounds DIR/sweep.csv: every bound holds"
  passed=$((passed + 1))
else
  echo "FAIL mcvar check --bounds $bounds DIR/sweep.csv: exit $rc"
  failed=$((failed + 1))
fi

# The command line's other exits: 1 when a bound fails (bounds at a quarter of
# the measured variances), 2 with FILE:LINE:COL for a spec that does not exist.
"$MCVAR" bounds "$tmp/quick/sweep.csv" --headroom 0.25 -o "$tmp/tight.csv" >/dev/null 2>&1
"$MCVAR" check --bounds "$tmp/tight.csv" "$tmp/quick/sweep.csv" >"$tmp/tight.out" 2>&1
rc=$?
if [ "$rc" = 1 ] && grep -q '^FAIL .*tight.csv:[0-9]*: variance of' "$tmp/tight.out"; then
  echo "ok   bounds at 1/4 of the variances: exit 1, $(grep -c '^FAIL' "$tmp/tight.out") failing rows printed"
  passed=$((passed + 1))
else
  echo "FAIL bounds at 1/4 of the variances: exit $rc"
  cat "$tmp/tight.out"
  failed=$((failed + 1))
fi
grep -v "^#" "$bounds" | head -n 1 >"$tmp/unknown.csv"
echo 'variance,nope:k=2,uniform,,64,64,1,1,,,,,,' >>"$tmp/unknown.csv"
"$MCVAR" check --bounds "$tmp/unknown.csv" >/dev/null 2>"$tmp/unknown.err"
rc=$?
line=$(grep -c . "$tmp/unknown.csv")
if [ "$rc" = 2 ] && grep -q "unknown.csv:$line:10: integrand: unknown integrand 'nope'" "$tmp/unknown.err"; then
  echo "ok   an unknown integrand in a bounds file: exit 2, $(cat "$tmp/unknown.err")"
  passed=$((passed + 1))
else
  echo "FAIL an unknown integrand in a bounds file: exit $rc: $(cat "$tmp/unknown.err")"
  failed=$((failed + 1))
fi
echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
