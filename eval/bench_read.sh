#!/usr/bin/env bash
# Whole-map sam-read time (issue 6: under 1 s for a 1000 x 400 sketch on 2 cores): the full read
# (nodes, edges, post-processing) with the bundled sketch models, best and median of RUNS, beside
# the baseline of the same invocation that only starts the binary (--help: LibTorch's start-up).
#   eval/bench_read.sh [MAP]      (default: the reference COM2_L3, 997 x 395, else a generated
#                                  1000 px sketch)
# Environment: BUILD (default build), RUNS (default 7), THREADS (default 2).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${BUILD:-$here/build}
RUNS=${RUNS:-7}
THREADS=${THREADS:-2}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
log() { printf 'bench_read: %s\n' "$*" >&2; }
# shellcheck source=eval/tools.sh
. "$here/eval/tools.sh"
read_tool=$(sam_tool sam-read) || exit 1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
map=${1:-$here/../shared/data/reference/hand_drawn/COM2_L3.jpeg}
if [ ! -f "$map" ]; then
    synth=$(sam_tool sam-synth) || exit 1
    "$synth" -t sketch -s 200000 -o "$tmp" > /dev/null
    map="$tmp/sketch_200000.png"
fi
# Seconds of one run of "$@", to the millisecond.
seconds() {
    local t0 t1
    t0=$(date +%s%N)
    "$@" > /dev/null 2>&1
    t1=$(date +%s%N)
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f\n", (b - a) / 1e9 }'
}
stats() {  # NAME then the times: best and median
    local name=$1; shift
    printf '%s\n' "$@" | sort -n | awk -v n="$name" '{a[NR]=$1} END {printf "%-34s best %.3f s  median %.3f s  (%d runs)\n", n, a[1], a[int((NR+1)/2)], NR}'
}
start=() full=() nodes=()
for _ in $(seq "$RUNS"); do
    start+=("$(seconds "$read_tool" --help)")
    nodes+=("$(seconds "$read_tool" --threads "$THREADS" --type sketch --stage nodes "$map")")
    full+=("$(seconds "$read_tool" --threads "$THREADS" --type sketch "$map")")
done
echo "map: $map, $THREADS LibTorch threads, $(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg)"
stats "start-up only (sam-read --help)" "${start[@]}"
stats "nodes stage (--stage nodes)" "${nodes[@]}"
stats "whole read (nodes + edges)" "${full[@]}"
