#!/bin/sh
# Round trip with the synthetic satellite worlds: sam-synth --georef writes GeoTIFF + OSM XML
# roads and the generator's ground truth; sam-annotate osm rebuilds the SAM from them; sam-eval
# scores it against the ground truth at several radii.
# usage: eval/osm/synth_round_trip.sh BUILD_DIR [FIRST_SEED=100] [COUNT=20]
set -eu
B=${1:?build dir}; S=${2:-100}; N=${3:-20}
D=$(mktemp -d)
"$B/tools/sam-synth/sam-synth" --type satellite --seed "$S" --count "$N" --georef --out "$D" > /dev/null
: > "$D/pairs.csv"
for f in "$D"/satellite_*.osm; do
  s=${f%.osm}
  "$B/tools/sam-annotate/sam-annotate" -q osm "$f" "$s.tif" -o "${s}_osm.graphml"
  echo "${s}_osm.graphml,$s.graphml,$(basename "$s")" >> "$D/pairs.csv"
done
for r in 50 20 10; do
  echo "radius $r px:"
  "$B/tools/sam-eval/sam-eval" --manifest "$D/pairs.csv" --radius "$r" | tail -2
done
rm -rf "$D"
