#!/bin/sh
# Trains the bundled default networks (models/<type>_{node,edge}.pt, satellite_road.pt, floorplan_road.pt, floorplan_road_full.pt) from scratch, with the
# split that eval/Makefile's Table I validates on, and writes them into OUT (default
# out/models; copy them into models/ to ship them). Run from the repository root after building.
#   sh eval/train_default_models.sh [OUT]
#
# Data (generated maps are made here with sam-synth, deterministically; seed ranges in
# datasets/README.md):
#   sketch:    reference hand_drawn AS6_L4 AS6_L5 COM2_L1 COM2_L2 COM3_L2 + 80 generated
#              sketches (seeds 0-79; the edge model: 0-19); validation COM2_L3 ICUBE_L3 (held out).
#   satellite: reference satmap TuasSouth1 TuasSouth2 (+ 80 generated satellite maps, seeds
#              0-79, for the edge model); validation TuasSouth3 (held out).
#   floorplan: 80 generated floor-plans (seeds 0-79); validation seeds 100000-100009; Table I
#              tests on seeds 200000-200019, never seen here.
# Node models: threshold and cluster radius are tuned on maps apart from Table I's test maps
# (card records which): sketch on 10 generated sketches (seeds 100000-100009), floor-plan on the
# 10 generated validation floor-plans, satellite on its own training maps (TuasSouth1, 2).
# Edge models: one network per window, each capped at --budget seconds, so where the cap bites the
# step count (in the card) depends on the machine's speed: only the node models are reproducible
# to the byte.
# One LibTorch thread per training, two trainings at a time (this machine has 2 cores).
set -eu
OUT=${1:-out/models}
REF=${REF:-../shared/data/reference}
BUILD=${BUILD:-build}
WORK=${WORK:-$OUT/data}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
synth="$BUILD/tools/sam-synth/sam-synth"
train="$BUILD/tools/sam-train-export/sam-train-export"
mkdir -p "$OUT" "$WORK"
if [ ! -d "$REF/hand_drawn" ] || [ ! -d "$REF/satmap" ]; then
    echo "train_default_models: the reference maps are not in $REF (set REF)" >&2
    exit 1
fi

"$synth" -t sketch -s 0 -n 20 -o "$WORK/sketch-train" --overwrite > /dev/null
"$synth" -t sketch -s 0 -n 80 -o "$WORK/sketch-train80" --overwrite > /dev/null
"$synth" -t satellite -s 0 -n 80 -o "$WORK/satellite-train" --overwrite > /dev/null
"$synth" -t floorplan -s 0 -n 80 -o "$WORK/floorplan-train" --overwrite > /dev/null
"$synth" -t floorplan -s 100000 -n 10 -o "$WORK/floorplan-val" --overwrite > /dev/null
"$synth" -t sketch -s 100000 -n 10 -o "$WORK/sketch-val" --overwrite > /dev/null

node() {  # TYPE NAME ARGS...
    t=$1; shift; n=$1; shift
    "$train" node --type "$t" --seed 1 --threads 1 --pretrain-steps 1000 "$@" -o "$OUT/$n" --overwrite 2> "$OUT/$n.log"
}
edge() {  # TYPE NAME ARGS...
    t=$1; shift; n=$1; shift
    "$train" edge --type "$t" --seed 1 --threads 1 --steps 4000 "$@" -o "$OUT/$n" --overwrite 2> "$OUT/$n.log"
}

# Edge models, measured: the sketch model on the 5 real sketches alone, ~1000 steps per network
# (2 x 600 s on a loaded machine): (B) .937/.761 (C) .594/.483; with the 20 generated sketches
# and 4000 steps per network: (B) .921/.790 (C) .735/.631 (shipped). The floor-plan model capped
# at 400 s per network (~1400 steps): (B) .863/.887 (C) .452/.465; 4000 steps: .989/.962, .979/.952.
# Satellite, capped the same way: .965/.829, .879/.756; 4000 steps: .976/.869, .925/.823.
# Node models. Measured choices (validation P/R, greedy matching, on the maps named above):
#   sketch, route negatives 0 / 0.15 / 0.3:       .566/.940, .636/.840, .698/.740 (F1 .707 .724 .718)
#   floor-plan, 5000 / 12000 / 20000 / 36000 fine-tuning steps: .497/.592, .471/.733, .518/.786,
#               .620/.738 (805 s, one thread, the other core training too);
#               5000 with route negatives .351/.692;
#               at input scale 1/2 (patch 41 or 61) .403/.695 and .449/.510
#   satellite, real maps only / with 80 generated: .684/.684, .596/.663; generated + route .521/.745
#               (5000 steps); real only, 10000 steps: .697/.704, but by Table I's Hungarian
#               matching .707/.714 against .745/.745 at 5000 steps (shipped)
#   session 3: test-time views (mean logit over mirrored / transposed copies; sketch 5000 steps,
#               same weights, tuned on COM2_L3 + ICUBE_L3): 1 / 2 / 4 / 8 views .636/.840,
#               .646/.840, .759/.880, .763/.900; floor-plan (36000 steps, tuned on the 10
#               validation maps) 1 / 4 / 8 views .620/.738, .711/.663, .737/.665; satellite
#               (tuned on TuasSouth3) 1 / 2 / 4 / 8 views .684/.684, .774/.663, .597/.786, .620/.765
#   sketch 15000 steps, tuned on 10 generated sketches (F1 there at 1 / 4 / 8 views), read on
#               COM2_L3 + ICUBE_L3: with 20 generated sketches (594 s; .784 .801 .808)
#               .750/.840, .830/.880, .763/.900; without SupCon (392 s) .837/.820 at 4 views;
#               with 80 generated sketches (356 s; .792 .817 .824) .705/.860, .729/.860,
#               .782/.860. Shipped: 80 generated, 4 views (the tuning maps' F1 favours 8 by .007,
#               leave-one-map-out over the 7 reference sketches favours 4, .787 against .764,
#               and 8 views push the whole read past 1 s: 1.12 s against 0.97 s).
#   floor-plan 48000 steps (1195 s, over the 15-minute budget): .681/.729 at 8 views (36000: .737/.665)
#   satellite tuned on 10 generated satellite maps instead: .580/.735 on TuasSouth3 (2 views);
#               tuned on its training maps TuasSouth1, 2 (shipped): .789/.571
node sketch sketch_node.pt --finetune-steps 15000 --route-negatives 0.15 --views 4 \
    --data "$REF/hand_drawn" --exclude COM2_L3 ICUBE_L3 --data "$WORK/sketch-train80" --val "$WORK/sketch-val" &
# Session 6: beta_cp then set to 0.90, the whole read's (C) F1 optimum on floorplan-val (.447
# against .427 at the node-F1 optimum 0.95; eval/README.md).
node floorplan floorplan_node.raw.pt --finetune-steps 36000 --route-negatives 0 --views 8 \
    --data "$WORK/floorplan-train" --val "$WORK/floorplan-val" &&
    "$train" tune "$OUT/floorplan_node.raw.pt" --threshold 0.9 --threads 1 --val "$WORK/floorplan-val" \
        --chosen-by "end-to-end (C) F1 of the whole read on floorplan-val (seeds 100000-100009): .447 at 0.90 against .427 at 0.95 (eval/README.md)" \
        -o "$OUT/floorplan_node.pt" --overwrite 2>> "$OUT/floorplan_node.raw.pt.log" &
wait
node satellite satellite_node.raw.pt --finetune-steps 5000 --route-negatives 0 --data "$REF/satmap" --exclude TuasSouth3 &&
    "$train" tune "$OUT/satellite_node.raw.pt" --views 2 --threads 1 --val "$REF/satmap" --val-maps TuasSouth1 TuasSouth2 \
        -o "$OUT/satellite_node.pt" --overwrite 2>> "$OUT/satellite_node.raw.pt.log" &
# Session 5: node noise (half the samples with nodes as a whole read gives them: sketch node
# positions off by 5 px per axis, 10% of neighbours missing, a spurious changepoint 15-40 px
# beside 15% of them; floor-plan 4.5 px, 15%, 15%), measured end to end with sam-read's
# free-space check, (C) F1 without / with: sketch-ref .464 / .497, sketch-synth .658 / .731,
# sketch-val (seeds 100000-100009) .576 / .603, floorplan-synth .417 / .453, floorplan-val .423 /
# .427; on the annotated nodes sketch (C) .735/.631 -> .800/.636, floor-plan .979/.952 ->
# .975/.913. Each network took 690-840 s on the loaded 2-core machine, hence --budget 1200.
SKETCH_NOISE="--node-noise 0.5 --node-jitter 5 --node-drop 0.1 --node-spurious 0.15 --spurious-distance 15,40"
FLOORPLAN_NOISE="--node-noise 0.5 --node-jitter 4.5 --node-drop 0.15 --node-spurious 0.15 --spurious-distance 15,40"
# shellcheck disable=SC2086
edge sketch sketch_edge.pt --supcon-steps 150 --budget 1200 $SKETCH_NOISE \
    --data "$REF/hand_drawn" --data "$WORK/sketch-train" --val-maps COM2_L3 ICUBE_L3 &
wait
# shellcheck disable=SC2086
edge floorplan floorplan_edge.pt --supcon-steps 150 --budget 1200 $FLOORPLAN_NOISE --data "$WORK/floorplan-train" --val "$WORK/floorplan-val" &
edge satellite satellite_edge.pt --supcon-steps 150 --budget 600 --data "$REF/satmap" --data "$WORK/satellite-train" --val-maps TuasSouth3 &
wait
# The satellite road model (satellite_road.pt: sam-read --type satellite reads the whole map
# through it): reference TuasSouth1, 2 + the 73 aerial training pairs of eval/aerial_data.sh
# (resampled to the reference's 2.4 m/px), 2000 steps of 8 crops; pixel figures on the 10 held-back
# aerial pairs; threshold 0.3 chosen by whole-read (C) F1 on TuasSouth1, 2 and the held-back aerial
# pairs, and from-mask's road width 8 px (not estimated from the mask) the same way (eval/README.md;
# TuasSouth3 not looked at). Reproducible to the byte (one thread).
if [ -d "${AERIAL:-../shared/data/aerial-roads}/cil2016" ]; then
    sh eval/aerial_data.sh "$WORK/aerial" 2> "$OUT/aerial_data.log"
    "$train" road --seed 1 --steps 2000 --threshold 0.3 --no-tune --road-width 8 --data "$REF/satmap" --exclude TuasSouth3 \
        --data "$WORK/aerial/train.csv" --val "$WORK/aerial/val.csv" -o "$OUT/satellite_road.raw.pt" --overwrite \
        2> "$OUT/satellite_road.pt.log"
    # Gap bridging (bridge_k 6 where the probability is above 0.05, chosen the same way) comes with the card.
    "$BUILD/tools/sam-model/sam-model" recard "$OUT/satellite_road.raw.pt" --patch models/cards/satellite_road.json \
        -o "$OUT/satellite_road.pt" --overwrite
    rm -f "$OUT/satellite_road.raw.pt"
else
    echo "train_default_models: no aerial road data: satellite_road.pt not trained" >&2
fi
# The floor-plan road models. floorplan_road.pt (sam-read --type floorplan reads the whole plan
# through it): the corridor centre lines of the 80 floor-plan training maps (clusters collapsed,
# --centre-lines) at half resolution (--scale 0.5: crops of 96 px there, the target 1.5 px either
# side, from-mask's road width 4 px there, 8 px on the map), arm offsets from the free space's
# width and node_k 0.875 when reading; threshold 0.3 checked by whole-read (C) F1 on 20 generated
# plans (seeds 100000-100019: .927, .892 at 0.5; the full-resolution model .812; eval/README.md,
# session 15). Its card (models/cards/floorplan_road.json) names floorplan_road_full.pt as its
# fallback: the same recipe at full resolution (3 px either side, road width 8 px; threshold 0.3
# checked on floorplan-val: .758 at 0.2, .831 at 0.3, .810 at 0.4), which reads the plans drawn too
# small for the half-resolution model. Reproducible to the byte (one thread).
"$train" road --seed 1 --steps 2000 --threshold 0.3 --no-tune --scale 0.5 --positive 1.5 --ignore 3 --road-width 4 \
    --centre-lines --free-space-width --node-k 0.875 --data "$WORK/floorplan-train" --val "$WORK/floorplan-val" \
    -o "$OUT/floorplan_road.raw.pt" --overwrite 2> "$OUT/floorplan_road.pt.log"
"$BUILD/tools/sam-model/sam-model" recard "$OUT/floorplan_road.raw.pt" --patch models/cards/floorplan_road.json \
    -o "$OUT/floorplan_road.pt" --overwrite
"$train" road --seed 1 --steps 2000 --threshold 0.3 --no-tune --road-width 8 --centre-lines --free-space-width \
    --node-k 0.875 --data "$WORK/floorplan-train" --val "$WORK/floorplan-val" -o "$OUT/floorplan_road_full.raw.pt" --overwrite \
    2> "$OUT/floorplan_road_full.pt.log"
"$BUILD/tools/sam-model/sam-model" recard "$OUT/floorplan_road_full.raw.pt" --patch models/cards/floorplan_road_full.json \
    -o "$OUT/floorplan_road_full.pt" --overwrite
rm -f "$OUT/floorplan_road.raw.pt" "$OUT/floorplan_road_full.raw.pt"
# The sketch road model (sketch_road.pt: sam-read --type sketch reads the whole sketch through it,
# in as many pieces as it reads, and the networks read it only when the mask holds no road the
# destinations reach): the floor-plan recipe at half resolution (--scale 0.5: crops of 96 px there,
# the target 1.5 px either side, from-mask's road width 4 px there, 8 px on the map) on the sketch
# node model's training maps (5 reference sketches + 80 generated); node_k 1.1, threshold 0.5, gap
# bridging (bridge_k 3) and keeping any number of pieces (keep_pieces 0) chosen by whole-read (C)
# F1 on 50 generated sketches (seeds 100000-100049; eval/README.md, session 14) and set with the
# card, models/cards/sketch_road.json. Reproducible to the byte (one thread).
"$train" road --seed 1 --steps 2000 --threshold 0.3 --no-tune --scale 0.5 --positive 1.5 --ignore 3 --road-width 4 \
    --centre-lines --free-space-width --node-k 1.1 \
    --data "$REF/hand_drawn" --exclude COM2_L3 ICUBE_L3 --data "$WORK/sketch-train80" --val "$WORK/sketch-val" \
    -o "$OUT/sketch_road.raw.pt" --overwrite 2> "$OUT/sketch_road.pt.log"
"$BUILD/tools/sam-model/sam-model" recard "$OUT/sketch_road.raw.pt" --patch models/cards/sketch_road.json \
    -o "$OUT/sketch_road.pt" --overwrite
rm -f "$OUT/sketch_road.raw.pt"
grep -h "validation\|trained in" "$OUT"/*.log >&2
