#!/usr/bin/env bash
# test_mpi.sh: a sweep or a render under mpirun writes the bytes of a
# one-process run. Cells and pixels are seeded by their own keys, so the rank
# that runs one cannot change it: sweep.csv (timing columns zeroed) is the same
# without MPI and at P = 1, 2 and 3 on the quick suite plus a pixel cell; the
# EXR of a render and of a reference at P = 2 equal the one-process files byte
# for byte. A worker rank SIGKILLed mid-sweep (mpirun then ends every rank)
# leaves a journal that `mcvar sweep --resume` finishes to the same sweep.csv;
# a bad spec under P = 3 exits 2 with one message (rank 0's) and no folder;
# a worker out of memory ends the run with exit 3, naming the rank and cell.
# Ranks are oversubscribed on this machine and started without ssh.
# Usage: test_mpi.sh MCVAR CSV_UNTIMED MPIRUN
set -u
mcvar=$1 untimed=$2 mpirun=$3
case "${LD_PRELOAD:-}" in
*vgpreload*)
  # Under valgrind (.ci/run traces children) every rank and mpirun itself
  # would be checked, Open MPI's own allocations included; the code the
  # ranks run is the one-process code the other tests check.
  echo "skip: under valgrind"
  exit 77
  ;;
esac
export OMPI_MCA_plm=isolated OMPI_MCA_btl_vader_single_copy_mechanism=none
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_mpi_yield_when_idle=1
# Under ASan, no leak check: Open MPI keeps start-up allocations of its
# plugins to the end, where LeakSanitizer can no longer name the plugin to
# suppress it; the one-process runs of the other tests are leak-checked.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
run() { "$mpirun" --oversubscribe --allow-run-as-root -n "$@"; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0
ok() { echo "ok   $*"; passed=$((passed + 1)); }
bad() { echo "FAIL $*"; failed=$((failed + 1)); }

# the quick suite (mc_suite_quick, integrands/registry.c) at its n, and a pixel
sweep=(-i poly:k=2 -i genz-gaussian:d=2 -i disk -i separable -i phong -i broad-narrow
  -i occluders -i pixel:scene=cornell-direct,x=20,y=20 -n 64,256,1024 -t 1)
"$mcvar" sweep "${sweep[@]}" -o "$tmp/alone" >/dev/null 2>&1 || bad "the sweep without MPI failed"
"$untimed" "$tmp/alone/sweep.csv" >"$tmp/alone.txt"
echo "# $(date +%T) sweeps"
for p in 1 2 3; do
  if run "$p" "$mcvar" sweep "${sweep[@]}" -o "$tmp/p$p" >/dev/null 2>"$tmp/err" &&
    cmp -s "$tmp/alone.txt" <("$untimed" "$tmp/p$p/sweep.csv"); then
    ok "sweep at P = $p: sweep.csv identical ($(($(wc -l <"$tmp/alone.txt") - 1)) cells)"
  else
    bad "sweep at P = $p: $(cat "$tmp/err")"
  fi
done
echo "# $(date +%T) renders"
# The same -o each time, moved away after: the EXR records its command line.
"$mcvar" render cornell-direct --spp 8 -m 2 -t 1 -o "$tmp/render" >/dev/null 2>&1
mv "$tmp/render" "$tmp/render-alone"
"$mcvar" reference cornell-direct --spp 8 -m 2 -t 1 -o "$tmp/ref.exr" >/dev/null 2>&1
mv "$tmp/ref.exr" "$tmp/ref-alone.exr"
if run 2 "$mcvar" render cornell-direct --spp 8 -m 2 -t 1 -o "$tmp/render" >/dev/null 2>"$tmp/err" &&
  cmp -s "$tmp/render-alone/cornell-direct.exr" "$tmp/render/cornell-direct.exr"; then
  ok "render at P = 2: EXR identical"
else
  bad "render at P = 2: $(cat "$tmp/err")"
fi
if run 2 "$mcvar" reference cornell-direct --spp 8 -m 2 -t 1 -o "$tmp/ref.exr" >/dev/null 2>"$tmp/err" &&
  cmp -s "$tmp/ref-alone.exr" "$tmp/ref.exr"; then
  ok "reference at P = 2: EXR identical"
else
  bad "reference at P = 2: $(cat "$tmp/err")"
fi

echo "# $(date +%T) kills"
# Kill rank 1 (found by its OMPI_COMM_WORLD_RANK) a while into a sweep.
args=(-i poly:k=2 -i genz-gaussian:d=2 -i occluders -i phong -n 64..16384 -m 48 -s 11 -t 1)
"$mcvar" sweep "${args[@]}" -o "$tmp/full" >/dev/null 2>&1 || bad "the uninterrupted sweep failed"
"$untimed" "$tmp/full/sweep.csv" >"$tmp/full.txt"
for resume in alone mpi; do
  dir=$tmp/killed-$resume
  "$mpirun" --oversubscribe --allow-run-as-root -n 2 "$mcvar" sweep "${args[@]}" -o "$dir" \
    >/dev/null 2>&1 &
  launcher=$!
  worker=
  for _ in $(seq 1 200); do
    for pid in $(pgrep -P "$launcher"); do
      tr '\0' '\n' <"/proc/$pid/environ" 2>/dev/null | grep -qx OMPI_COMM_WORLD_RANK=1 && worker=$pid
    done
    [ -n "$worker" ] && break
    sleep 0.01
  done
  # a moment within the cells: once 20 rows are in the journal
  for _ in $(seq 1 2000); do
    [ -f "$dir/sweep.journal" ] && [ "$(wc -l <"$dir/sweep.journal")" -gt 20 ] && break
    sleep 0.005
  done
  [ -n "$worker" ] && kill -KILL "$worker"
  wait "$launcher" 2>/dev/null
  killed_rc=$?
  if [ -e "$dir/sweep.csv" ] || [ -z "$worker" ]; then
    bad "kill ($resume): the sweep ended before rank 1 was killed (rc $killed_rc)"
    continue
  fi
  journaled=$(($(wc -l <"$dir/sweep.journal") - 1))
  if [ "$resume" = alone ]; then
    "$mcvar" sweep --resume "$dir" >/dev/null 2>"$tmp/err"
  else
    run 3 "$mcvar" sweep --resume "$dir" >/dev/null 2>"$tmp/err"
  fi
  rc=$?
  if [ "$rc" = 0 ] && cmp -s "$tmp/full.txt" <("$untimed" "$dir/sweep.csv"); then
    ok "rank 1 SIGKILLed ($journaled cells journaled, mpirun exit $killed_rc), resumed $resume: identical"
  else
    bad "rank 1 SIGKILLed, resumed $resume: rc $rc: $(cat "$tmp/err")"
  fi
done

# A worker out of memory (a 700 MB address space on rank 1 alone, the
# multiple-program form of mpirun; the one cell goes to the worker first):
# exit 3, a message naming rank 1 and the cell, the journal kept. ASan
# reserves more address space than that, so a sanitized build skips it.
if ldd "$mcvar" | grep -q libasan; then
  echo "skip a worker out of memory: ASan needs more address space"
else
  "$mpirun" --oversubscribe --allow-run-as-root -n 1 "$mcvar" sweep -i poly:k=2 -e uniform -n 16 \
    -m 100000000 -t 1 -o "$tmp/oom" : -n 1 sh -c "ulimit -v 700000; exec '$mcvar' sweep" \
    >/dev/null 2>"$tmp/err"
  rc=$?
  if [ "$rc" = 3 ] && grep -q '^mcvar sweep: rank 1 failed on cell poly:k=2, uniform, n = 16: ' "$tmp/err" &&
    [ -f "$tmp/oom/sweep.journal" ] && [ ! -e "$tmp/oom/sweep.csv" ]; then
    ok "a worker out of memory: exit 3: $(grep '^mcvar' "$tmp/err")"
  else
    bad "a worker out of memory: rc $rc: $(cat "$tmp/err")"
  fi
fi

run 3 "$mcvar" sweep -i no-such-integrand -o "$tmp/badspec" >/dev/null 2>"$tmp/err"
rc=$?
messages=$(grep -c '^mcvar' "$tmp/err")
if [ "$rc" = 2 ] && [ "$messages" = 1 ] && [ ! -e "$tmp/badspec" ]; then
  ok "bad spec at P = 3: exit 2, one message: $(grep '^mcvar' "$tmp/err")"
else
  bad "bad spec at P = 3: rc $rc, $messages messages: $(cat "$tmp/err")"
fi
echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
