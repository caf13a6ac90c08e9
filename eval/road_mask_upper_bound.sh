#!/bin/bash
# What from-mask makes of a perfect road mask (issue 14 section 3): each reference satellite
# annotation's edges drawn as 7 px roads (eval/road_mask_from_sam.py), read back by
# `sam-annotate from-mask --destinations` and scored end to end against the annotation.
#   eval/road_mask_upper_bound.sh [OUT]   (default out/road_ub; BUILD, REF, WIDTH)
set -eu
OUT=${1:-out/road_ub}
BUILD=${BUILD:-build}
REF=${REF:-../shared/data/reference/satmap}
WIDTH=${WIDTH:-7}
PY=${PYTHON:-/usr/bin/python3}
if [ ! -f "$REF/TuasSouth3_graph.json" ]; then
    echo "road_mask_upper_bound: the reference satellite maps are not in $REF (set REF)" >&2
    exit 1
fi
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
: > "$OUT/e2e.csv"
for m in TuasSouth1 TuasSouth2 TuasSouth3; do
    "$BUILD/tools/sam-annotate/sam-annotate" -q import --type satellite "$REF/${m}_graph.json" -o "$OUT/$m.gt.graphml" --overwrite
    "$PY" "$(dirname "$0")/road_mask_from_sam.py" "$REF/${m}_graph.json" "$REF/$m.png" "$OUT/$m.mask.png" "$WIDTH"
    "$BUILD/tools/sam-annotate/sam-annotate" -q from-mask "$REF/$m.png" "$OUT/$m.mask.png" \
        --destinations "$OUT/$m.gt.graphml" -o "$OUT/$m.graphml" --overwrite
    echo "$OUT/$m.graphml,$OUT/$m.gt.graphml,$m" >> "$OUT/e2e.csv"
done
"$BUILD/tools/sam-eval/sam-eval" --edges end-to-end --manifest "$OUT/e2e.csv"
