#!/usr/bin/env bash
# Leave-one-map-out evaluation of node prediction (Table I task (A)) on the reference maps of one
# type, with the recipe of the bundled model of that type (models/README.md). For each reference
# map: train phi_node on the other reference maps (plus the generated maps the recipe adds), tune
# beta_cp and the cluster radius on maps that are NOT the held-out one, read the held-out map
# with sam-read --stage nodes, and score all folds together with sam-eval (Hungarian matching,
# counts summed over the maps).
#   eval/lomo_nodes.sh sketch|satellite [OUT]        (from the repository root, after building)
# Tuning set: sketch, 10 generated sketches (seeds 100000-100009); satellite, the fold's own
# training maps (the generated satellite maps read differently from the real crops).
# Variables: BUILD (build), REF (../shared/data/reference), JOBS (2 folds at once, one LibTorch
# thread each), STEPS (fine-tuning steps; default the recipe's). Takes about 25 min for the 7
# sketches and 10 min for the 3 satellite crops on this project's 2-core machine.
# Prints the per-map and total (A) table on stdout; writes OUT/lomo.txt and OUT/A.json.
set -euo pipefail
type=${1:?usage: eval/lomo_nodes.sh sketch|satellite [OUT]}
OUT=${2:-out/lomo-$type}
BUILD=${BUILD:-build}
REF=${REF:-${SAM_REFERENCE_DIR:-../shared/data/reference}}
JOBS=${JOBS:-2}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}

log() { printf 'lomo_nodes: %s\n' "$*" >&2; }
# shellcheck source=eval/tools.sh
. "$(dirname "$0")/tools.sh"
find_sam_tools || exit 1
TRAIN=$(sam_tool sam-train-export) || exit 1

case $type in
sketch)
    dir=$REF/hand_drawn
    recipe=(--pretrain-steps 1000 --finetune-steps "${STEPS:-15000}" --route-negatives 0.15 --views 4)
    ;;
satellite)
    dir=$REF/satmap
    recipe=(--pretrain-steps 1000 --finetune-steps "${STEPS:-5000}" --route-negatives 0 --views 2)
    ;;
*) log "unknown type '$type' (sketch or satellite)"; exit 2 ;;
esac
if [ ! -d "$dir" ]; then
    log "the reference maps are not in $dir (set REF): nothing to do"
    exit 0
fi
maps=()
for f in "$dir"/*_graph.json; do
    n=$(basename "$f" _graph.json)
    maps+=("$n")
done
[ "${#maps[@]}" -ge 2 ] || { log "fewer than 2 reference maps in $dir"; exit 1; }
mkdir -p "$OUT/gt" "$OUT/pred" "$OUT/models" "$OUT/logs"

extra=()
if [ "$type" = sketch ]; then
    "$SAM_SYNTH" -q -t sketch -s 0 -n 80 -o "$OUT/train-generated" --overwrite > /dev/null
    "$SAM_SYNTH" -q -t sketch -s 100000 -n 10 -o "$OUT/tune-generated" --overwrite > /dev/null
    extra=(--data "$OUT/train-generated")
fi

fold() { # HELD
    local held=$1 m others=()
    for m in "${maps[@]}"; do [ "$m" = "$held" ] || others+=("$m"); done
    "$TRAIN" node --type "$type" --seed 1 --threads 1 "${recipe[@]}" --data "$dir" "${extra[@]}" --exclude "$held" \
        -o "$OUT/models/$held.raw.pt" --overwrite 2> "$OUT/logs/$held.train.log"
    if [ "$type" = sketch ]; then
        "$TRAIN" tune "$OUT/models/$held.raw.pt" --val "$OUT/tune-generated" --threads 1 \
            -o "$OUT/models/$held.pt" --overwrite 2> "$OUT/logs/$held.tune.log"
    else
        "$TRAIN" tune "$OUT/models/$held.raw.pt" --val "$dir" --val-maps "${others[@]}" --threads 1 \
            -o "$OUT/models/$held.pt" --overwrite 2> "$OUT/logs/$held.tune.log"
    fi
    "$SAM_ANNOTATE" import "$dir/${held}_graph.json" --type "$type" -o "$OUT/gt/$held.graphml" --overwrite
    "$SAM_READ" --stage nodes --threads 1 --node-model "$OUT/models/$held.pt" "$(ref_image "$dir" "$held")" \
        -o "$OUT/pred/$held.graphml" --overwrite 2> "$OUT/logs/$held.read.log"
    log "$held: $(grep -h 'validation on' "$OUT/logs/$held.tune.log" | sed 's/.*validation/tuned:/')"
}

log "$type: ${#maps[@]} folds (${maps[*]}), $JOBS at a time"
run_folds "$JOBS" fold "${maps[@]}"
fold_manifest "$OUT" A.csv "${maps[@]}"
"$SAM_EVAL" --manifest "$OUT/A.csv" --json > "$OUT/A.json"
"$SAM_EVAL" --manifest "$OUT/A.csv" | tee "$OUT/lomo.txt"
