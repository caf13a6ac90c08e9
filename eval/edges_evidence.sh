#!/bin/sh
# Edge-prediction evidence (issue 6): trains the sketch edge model on a fixed split of the
# reference sketches and measures (B)/(C) with the paper's protocol (edges predicted on the
# annotated nodes) on the held-out ones, per scale and merged, for several thresholds; then
# times the edge stage on a 1000 x 400 sketch.
#   BUILD=build REF=../shared/data/reference sh eval/edges_evidence.sh
# Split (fixed, documented): train AS6_L4 AS6_L5 COM2_L1 COM2_L2 COM3_L2; validate COM2_L3 ICUBE_L3.
# Threads: 1. On this shared 2-core machine (load ~10) two LibTorch threads were 10x slower
# than one (OpenMP threads oversubscribed); pass THREADS=2 on an idle machine.
set -eu
BUILD=${BUILD:-build}
REF=${REF:-../shared/data/reference}
THREADS=${THREADS:-1}
OUT=${OUT:-/tmp/sam_edges_evidence}
mkdir -p "$OUT"
"$BUILD/tools/sam-train-export/sam-train-export" edge --type sketch --data "$REF/hand_drawn" \
  --val-maps COM2_L3 ICUBE_L3 --windows 200,400 --supcon-steps 150 --steps 2000 --budget 600 \
  --threads "$THREADS" --seed 1 -o "$OUT/sketch_edge.pt" --overwrite
"$BUILD/eval/eval_edges" --model "$OUT/sketch_edge.pt" --maps "$REF/hand_drawn" --names COM2_L3 ICUBE_L3 \
  --thresholds 0.5,0.3,0.2,0.1 --threads "$THREADS" --per-map
"$BUILD/eval/bench_edges" --model "$OUT/sketch_edge.pt" --maps "$REF/hand_drawn" --name ICUBE_L3 --runs 5 \
  --threads "$THREADS"
