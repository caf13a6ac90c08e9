#!/bin/sh
# Satellite training data from the real aerial road masks (issue 14 section 3): one SAM per
# image by `sam-annotate from-mask`, and manifests that resample each map to the reference
# crops' ground resolution (about 2.4 m/px) when a trainer loads it.
#   sh eval/aerial_data.sh [OUT]      (default out/aerial; run from the repository root)
# Writes OUT/NAME.graphml (in the image's own pixels) and
#   OUT/train.csv  the pairs to train on (image,graph,scale),
#   OUT/val.csv    10 held-back cil2016 pairs (satImage_008, 016, ..., 080), never trained on.
# Scales: cil2016 0.6 m/px -> 0.25, DeepGlobe 0.5 m/px -> 0.5/2.4 (README of the data).
# The images stay where they are (they may not be copied: the manifests name them in place).
set -eu
OUT=${1:-out/aerial}
AERIAL=${AERIAL:-../shared/data/aerial-roads}
BUILD=${BUILD:-build}
annotate="$BUILD/tools/sam-annotate/sam-annotate"
if [ ! -d "$AERIAL/cil2016/images" ]; then
    echo "aerial_data: the aerial road data is not in $AERIAL (set AERIAL)" >&2
    exit 1
fi
mkdir -p "$OUT"
AERIAL=$(cd "$AERIAL" && pwd)
printf 'image,graph,scale\n' > "$OUT/train.csv.tmp"
printf 'image,graph,scale\n' > "$OUT/val.csv.tmp"
failed=0
for img in "$AERIAL"/cil2016/images/satImage_*.png; do
    name=$(basename "$img" .png)
    if ! "$annotate" -q from-mask "$img" "$AERIAL/cil2016/groundtruth/$name.png" -o "$OUT/$name.graphml" --overwrite; then
        failed=$((failed + 1)); continue
    fi
    n=${name#satImage_}
    if [ $((1${n} % 8)) -eq 0 ]; then list=val; else list=train; fi   # 1008, 1016, ...: every 8th
    printf '%s,%s,0.25\n' "$img" "$name.graphml" >> "$OUT/$list.csv.tmp"
done
for img in "$AERIAL"/deepglobe/*_sat.jpg; do
    id=$(basename "$img" _sat.jpg)
    name=deepglobe_$id
    if ! "$annotate" -q from-mask "$img" "$AERIAL/deepglobe/${id}_mask.png" -o "$OUT/$name.graphml" --overwrite; then
        failed=$((failed + 1)); continue
    fi
    printf '%s,%s,0.208333\n' "$img" "$name.graphml" >> "$OUT/train.csv.tmp"
done
mv "$OUT/train.csv.tmp" "$OUT/train.csv"
mv "$OUT/val.csv.tmp" "$OUT/val.csv"
echo "aerial_data: $(($(wc -l < "$OUT/train.csv") - 1)) training and $(($(wc -l < "$OUT/val.csv") - 1)) validation maps in $OUT; $failed failed" >&2
