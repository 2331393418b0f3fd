#!/bin/sh
# mpi_scaling.sh MCVAR MPIRUN: the default sweep (mcvar sweep -t 1, every
# default integrand, estimator and n) on one process and under mpirun on 2
# ranks of one thread each, the wall time of each and their ratio (the target
# is 1.8x on two free cores), and rank 0's dispatch CPU time per cell handed
# to a worker (from the sweep's own line on stderr); tests/test_mpi.sh checks
# that the two write the same sweep.csv. MCVAR_MPI_BENCH_ARGS replaces the
# sweep's arguments (a quick look: "--quick").
set -eu
mcvar=${1:?usage: mpi_scaling.sh MCVAR MPIRUN}
mpirun=${2:?usage: mpi_scaling.sh MCVAR MPIRUN}
args=${MCVAR_MPI_BENCH_ARGS:-}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
export OMPI_MCA_plm=isolated OMPI_MCA_btl_vader_single_copy_mechanism=none
export OMPI_MCA_rmaps_base_oversubscribe=1

seconds() { # OUT ERR COMMAND...: the wall time of COMMAND, in seconds
    out=$1 err=$2
    shift 2
    t0=$(date +%s%N)
    "$@" >"$out" 2>"$err"
    echo $((($(date +%s%N) - t0) / 1000000)) | awk '{ printf "%.2f", $1 / 1000 }'
}
# shellcheck disable=SC2086 # args is a word list
one=$(seconds "$dir/one.out" "$dir/one.err" "$mcvar" sweep $args -t 1 -o "$dir/one")
# shellcheck disable=SC2086
two=$(seconds /dev/null "$dir/two.err" "$mpirun" --oversubscribe --allow-run-as-root -n 2 \
    "$mcvar" sweep $args -t 1 -o "$dir/two")
cells=$(sed -n 's/.*sweep.csv (\([0-9]*\) cells.*/\1/p' "$dir/one.out")
echo "default sweep${args:+ ($args)}: $cells cells"
echo "  1 rank  x 1 thread: $one s"
echo "  2 ranks x 1 thread: $two s  ($(echo "$one $two" | awk '{ printf "%.2f", $1 / $2 }')x)"
grep 'ranks:' "$dir/two.err" | sed 's/^/  /'
