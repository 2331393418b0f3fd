#!/usr/bin/env bash
# test_cli.sh: the sweep command line (issue 2).
# - Determinism: the same sweep with -t 1 and -t 2 gives byte-identical CSV once
#   the timing columns are zeroed (csv_untimed).
# - Bad input: each class exits 2 (3 for an unwritable folder) with a one-line
#   message naming the problem, and leaves no sweep.csv.
# Usage: test_cli.sh MCVAR CSV_UNTIMED
set -u
mcvar=$1 untimed=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0
ok() { echo "ok   $*"; passed=$((passed + 1)); }
bad() { echo "FAIL $*"; failed=$((failed + 1)); }

args=(-i poly:k=2 -i separable -i occluders -i broad-narrow -n 16,100 -m 9 -s 5)
"$mcvar" sweep "${args[@]}" -t 1 -o "$tmp/t1" 2>/dev/null
"$mcvar" sweep "${args[@]}" -t 2 -o "$tmp/t2" 2>/dev/null
if [ -s "$tmp/t1/sweep.csv" ] && cmp -s <("$untimed" "$tmp/t1/sweep.csv") <("$untimed" "$tmp/t2/sweep.csv"); then
  ok "sweep -t 1 and -t 2 give identical CSV apart from timing ($(wc -l <"$tmp/t1/sweep.csv") lines)"
else
  bad "sweep -t 1 and -t 2 differ"
fi
if head -1 "$tmp/t1/sweep.csv" | grep -q '^integrand,estimator,dim,n,replicates,seed,reference,mean,bias,bias_stderr,bias_t,variance,variance_lo,variance_hi,per_sample_variance,rmse,rel_rmse,ns_per_sample,efficiency,time_to_1pct_s,nonfinite,threads'; then
  ok "the CSV header has the design's columns in order"
else
  bad "CSV header: $(head -1 "$tmp/t1/sweep.csv")"
fi

# expect CODE PATTERN ARGS...: exit CODE, stderr matching PATTERN, no sweep.csv.
expect() {
  local code=$1 pattern=$2
  shift 2
  local out="$tmp/bad$RANDOM"
  "$mcvar" sweep -o "$out" "$@" 2>"$tmp/err"
  local rc=$?
  local lines
  lines=$(grep -c . "$tmp/err")
  if [ "$rc" = "$code" ] && grep -q -- "$pattern" "$tmp/err" && [ ! -e "$out/sweep.csv" ] && [ "$lines" -le 2 ]; then
    ok "sweep $* -> exit $rc: $(head -1 "$tmp/err")"
  else
    bad "sweep $* -> exit $rc (want $code, /$pattern/, no sweep.csv): $(cat "$tmp/err")"
  fi
}
expect 2 "unknown integrand 'nope'" -i nope -n 16
expect 2 "unknown estimator 'bogus'" -e bogus -n 16
expect 2 "unknown key 'q'" -i poly:q=1 -n 16
expect 2 "key 'k'" -i poly:k=-1 -n 16
expect 2 "key 'd'" -i genz-gaussian:d=99 -n 16
expect 2 "n must be" -i poly -n 0
expect 2 "range" -i poly -n 0..16
expect 2 "-m needs" -i poly -m 1
expect 2 "unknown option" -i poly --frobnicate
expect 2 "no technique 'nope'" -i phong -e importance:technique=nope
expect 2 "no estimator applies" -i poly:k=2 -e roulette
mkdir -p "$tmp/ro" && chmod 555 "$tmp/ro"
if [ "$(id -u)" = 0 ]; then
  # root writes anywhere: use a path under a regular file instead
  touch "$tmp/file"
  expect 3 "cannot create" -i poly -n 16 -o "$tmp/file/sub"
else
  expect 3 "not writable" -i poly -n 16 -o "$tmp/ro"
fi

# points: columns u0..u{D-1}, one row per point, the same bytes for the same
# seed, a picture, and the net check of each 2-D group.
"$mcvar" points sobol -n 256 -d 5 -s 3 --csv "$tmp/p1.csv" --image "$tmp/p.png" >"$tmp/p.out"
"$mcvar" points sobol -n 256 -d 5 -s 3 --csv "$tmp/p2.csv" >/dev/null
if [ "$(head -1 "$tmp/p1.csv")" = u0,u1,u2,u3,u4 ] && [ "$(wc -l <"$tmp/p1.csv")" = 257 ] &&
  cmp -s "$tmp/p1.csv" "$tmp/p2.csv" && [ -s "$tmp/p.png" ] &&
  [ "$(grep -c 'holds exactly one point' "$tmp/p.out")" = 2 ]; then
  ok "points sobol -n 256 -d 5: CSV u0..u4, 256 rows, repeatable, PNG, two (0,8,2)-nets"
else
  bad "points sobol -n 256 -d 5: $(cat "$tmp/p.out")"
fi
echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
