#!/usr/bin/env bash
# Leave-one-map-out evaluation of the whole sketch read through the road model (what
# `sam-read --type sketch` gives; issue 14 section 2): for each of the 7 reference sketches, train
# the sketch road model with the bundled recipe (eval/train_default_models.sh) on the other 6 and
# the 80 generated training sketches, give it the bundled card's reading parameters (threshold,
# node_k, gap bridging, keep_pieces: chosen on generated sketches, never on a reference map), read
# the held-out sketch with its destinations given, and score all folds with sam-eval: (A)
# changepoints and end-to-end (B), (C), counts summed over the maps.
#   eval/lomo_roads.sh [OUT]                       (from the repository root, after building)
# The default read falls back to the bundled node and edge networks where the road mask holds no
# road the destinations reach; those networks were trained on 5 of the 7 maps, so a fold that
# falls back is reported as such (and is not held out).
# Variables: BUILD (build), REF (../shared/data/reference), JOBS (2 folds at once, one thread
# each), STEPS (2000, the recipe's). About 35 min on this project's 2-core machine.
# Prints the per-map and total table on stdout; writes OUT/lomo.txt and OUT/e2e.json.
set -euo pipefail
OUT=${1:-out/lomo-roads-sketch}
BUILD=${BUILD:-build}
REF=${REF:-${SAM_REFERENCE_DIR:-../shared/data/reference}}
JOBS=${JOBS:-2}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}

log() { printf 'lomo_roads: %s\n' "$*" >&2; }
# shellcheck source=eval/tools.sh
. "$(dirname "$0")/tools.sh"
find_sam_tools || exit 1
TRAIN=$(sam_tool sam-train-export) || exit 1
MODEL=$(sam_tool sam-model) || exit 1
MODELS=${MODELS:-models}

dir=$REF/hand_drawn
if [ ! -d "$dir" ]; then
    log "the reference sketches are not in $dir (set REF): nothing to do"
    exit 0
fi
maps=()
for f in "$dir"/*_graph.json; do maps+=("$(basename "$f" _graph.json)"); done
[ "${#maps[@]}" -ge 2 ] || { log "fewer than 2 reference sketches in $dir"; exit 1; }
mkdir -p "$OUT/gt" "$OUT/pred" "$OUT/models" "$OUT/logs"
"$SAM_SYNTH" -q -t sketch -s 0 -n 80 -o "$OUT/train-generated" --overwrite > /dev/null
"$SAM_SYNTH" -q -t sketch -s 100000 -n 10 -o "$OUT/val-generated" --overwrite > /dev/null
# The bundled card's reading parameters, nothing else (the fold's own card keeps its training record).
python3 -c 'import json,sys; print(json.dumps({"params": json.load(open(sys.argv[1]))["params"]}))' \
    models/cards/sketch_road.json > "$OUT/params.json"

fold() { # HELD
    local held=$1 d=$OUT/models/$1 f
    mkdir -p "$d"
    for f in "$MODELS"/*; do ln -sf "$(realpath "$f")" "$d/"; done
    rm -f "$d/sketch_road.pt"
    "$TRAIN" road --seed 1 --steps "${STEPS:-2000}" --threshold 0.3 --no-tune --scale 0.5 --positive 1.5 --ignore 3 \
        --road-width 4 --centre-lines --free-space-width --node-k 1.1 --data "$dir" --exclude "$held" \
        --data "$OUT/train-generated" --val "$OUT/val-generated" -o "$d/sketch_road.raw.pt" --overwrite \
        2> "$OUT/logs/$held.train.log"
    "$MODEL" recard "$d/sketch_road.raw.pt" --patch "$OUT/params.json" -o "$d/sketch_road.pt" --overwrite
    rm -f "$d/sketch_road.raw.pt"
    "$SAM_ANNOTATE" import "$dir/${held}_graph.json" --type sketch -o "$OUT/gt/$held.graphml" --overwrite
    SAM_MODEL_DIR=$d "$SAM_READ" -v --type sketch --threads 1 --destinations "$OUT/gt/$held.graphml" \
        "$(ref_image "$dir" "$held")" -o "$OUT/pred/$held.graphml" --overwrite 2> "$OUT/logs/$held.read.log"
    if grep -q "read with the node and edge networks instead" "$OUT/logs/$held.read.log"; then
        log "$held: the road read was not kept: read by the bundled networks (not held out from them)"
    else
        log "$held: $(grep -h 'the SAM:' "$OUT/logs/$held.read.log" | sed 's/^sam-read: //')"
    fi
}

log "${#maps[@]} folds (${maps[*]}), $JOBS at a time"
run_folds "$JOBS" fold "${maps[@]}"
fold_manifest "$OUT" m.csv "${maps[@]}"
"$SAM_EVAL" --manifest "$OUT/m.csv" --edges end-to-end --json > "$OUT/e2e.json"
"$SAM_EVAL" --manifest "$OUT/m.csv" --edges end-to-end | tee "$OUT/lomo.txt"
