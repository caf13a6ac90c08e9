#!/usr/bin/env bash
# Batch throughput (issue 12): N generated floor-plans (sam-synth seeds 200000..) and the 7
# reference sketches, read with the bundled models three ways in one invocation, on 2 cores:
#   per-map   one sam-read process per map, two at a time (xargs -P 2, --threads 1): the baseline
#   batch     one sam-read --manifest process for all maps (--threads 2: two maps side by side)
#   batch x2  two batch processes, each half the maps (--threads 1; two 1-thread processes beat
#             one 2-thread process on 2 cores)
# and prints maps per minute, the ratio to per-map, and the peak memory (largest process), after
# checking that every way wrote the same bytes.
#   eval/bench_batch.sh [N]      (default 100)
# Environment: BUILD (default build), REF (default ../shared/data/reference; sketches skipped
# with a message when absent).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${BUILD:-$here/build}
REF=${REF:-$here/../shared/data/reference}
N=${1:-100}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
log() { printf 'bench_batch: %s\n' "$*" >&2; }
# shellcheck source=eval/tools.sh
. "$here/eval/tools.sh"
read_tool=$(sam_tool sam-read) || exit 1
synth=$(sam_tool sam-synth) || exit 1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$synth" -q -t floorplan -s 200000 -n "$N" -o "$tmp/maps" > /dev/null
printf 'image,type\n' > "$tmp/all.csv"
for f in "$tmp"/maps/*.png; do case $f in *_mask.png) ;; *) printf '%s,floorplan\n' "$f" >> "$tmp/all.csv" ;; esac; done
if [ -d "$REF/hand_drawn" ]; then
    for f in "$REF"/hand_drawn/*.jpeg "$REF"/hand_drawn/*.jpg "$REF"/hand_drawn/*.png; do
        [ -f "$f" ] && printf '%s,sketch\n' "$f" >> "$tmp/all.csv"
    done
else
    log "no reference sketches in $REF: floor-plans only"
fi
maps=$(($(wc -l < "$tmp/all.csv") - 1))
log "$maps maps"
# Seconds and peak RSS (MB) of "$@" (GNU time: the largest process of the tree).
measure() {  # NAME CMD...
    local name=$1; shift
    local t0 t1
    t0=$(date +%s%N)
    /usr/bin/time -f %M -o "$tmp/$name.rss" "$@" > /dev/null 2> "$tmp/$name.log" || { log "$name failed:"; tail -5 "$tmp/$name.log" >&2; exit 1; }
    t1=$(date +%s%N)
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f\n", (b - a) / 1e9 }' > "$tmp/$name.s"
}
mkdir -p "$tmp/per-map" "$tmp/batch" "$tmp/batch2"
tail -n +2 "$tmp/all.csv" > "$tmp/list"
# One process per map: a helper script per line of the list, two at a time.
cat > "$tmp/one.sh" <<'ONE'
#!/bin/sh
img=${1%,*}; type=${1##*,}
base=$(basename "$img"); exec "$SAM_READ" -q --threads 1 --type "$type" "$img" -o "$OUT/${base%.*}.graphml"
ONE
per_map() { SAM_READ=$read_tool OUT=$tmp/per-map xargs -P 2 -I{} sh "$tmp/one.sh" {} < "$tmp/list"; }
export tmp read_tool
export -f per_map
measure per-map bash -c per_map
measure batch "$read_tool" -q --threads 2 --manifest "$tmp/all.csv" --out-dir "$tmp/batch"
head -1 "$tmp/all.csv" > "$tmp/a.csv"; head -1 "$tmp/all.csv" > "$tmp/b.csv"
awk 'NR > 1 && NR % 2 == 0' "$tmp/all.csv" >> "$tmp/a.csv"; awk 'NR > 1 && NR % 2 == 1' "$tmp/all.csv" >> "$tmp/b.csv"
two_batches() {
    "$read_tool" -q --threads 1 --manifest "$tmp/a.csv" --out-dir "$tmp/batch2" & local a=$!
    "$read_tool" -q --threads 1 --manifest "$tmp/b.csv" --out-dir "$tmp/batch2" & local b=$!
    local rc=0
    wait $a || rc=1
    wait $b || rc=1
    return $rc
}
export -f two_batches
measure batch2 bash -c two_batches
# The way a map is read must not change what is read, except the thread count in the provenance.
strip() { sed 's/"compute_threads":{[^}]*}//' "$1"; }
for f in "$tmp"/per-map/*.graphml; do
    b=$(basename "$f")
    for other in batch batch2; do
        if ! cmp -s <(strip "$f") <(strip "$tmp/$other/$b"); then log "$b differs between per-map and $other"; exit 1; fi
    done
done
base=$(cat "$tmp/per-map.s")
printf '%-10s %8s %12s %8s %10s\n' way seconds maps/min ratio "peak MB"
for w in per-map batch batch2; do
    s=$(cat "$tmp/$w.s")
    awk -v w="$w" -v s="$s" -v n="$maps" -v b="$base" -v kb="$(tail -1 "$tmp/$w.rss")" \
        'BEGIN { printf "%-10s %8.1f %12.1f %8.2f %10.0f\n", w, s, 60 * n / s, b / s, kb / 1024 }'
done
