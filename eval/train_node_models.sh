#!/bin/sh
# Trains the node models whose figures the report quotes (fixed split, documented here):
#   sketch:    train AS6_L4 COM2_L1 COM2_L2 COM3_L2 ICUBE_L3, validate AS6_L5 COM2_L3
#   satellite: train TuasSouth1 TuasSouth2, validate TuasSouth3
# Usage: eval/train_node_models.sh OUTDIR   (from the repository root, after building)
set -e
out=${1:-out/models}
ref=${SAM_REFERENCE_DIR:-../shared/data/reference}
tool=build/tools/sam-train-export/sam-train-export
# Step counts: the defaults (250 + 500) are sized for 15 min on an idle 2-core machine (about
# 1 s of CPU per SupCon step measured under load; not timed on an idle machine); the measured runs
# used STEPS="--pretrain-steps 120 --finetune-steps 240" on a machine shared by 6 builds.
steps=${STEPS:-}
# Under oversubscribed cores, spinning OpenMP workers waste the time slices of the others.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
mkdir -p "$out"
$tool node --type sketch --data "$ref/hand_drawn" --val-maps AS6_L5 --val-maps COM2_L3 --seed 1 $steps \
    -o "$out/sketch_supcon.pt" --overwrite 2> "$out/sketch_supcon.log"
$tool node --type sketch --data "$ref/hand_drawn" --val-maps AS6_L5 --val-maps COM2_L3 --seed 1 $steps --no-pretrain \
    -o "$out/sketch_nopretrain.pt" --overwrite 2> "$out/sketch_nopretrain.log"
$tool node --type satellite --data "$ref/satmap" --val-maps TuasSouth3 --seed 1 $steps \
    -o "$out/satellite_supcon.pt" --overwrite 2> "$out/satellite_supcon.log"
