#!/usr/bin/env bash
# Throughput of sam-synth on ONE core: maps per minute per type, files written included.
# Usage: eval/bench_synth.sh [COUNT] [SIZE]   (default 60 maps of ~1000 px per type)
# Pins the process to one CPU with taskset (all OpenCV threads share it), so the figure is
# per core. Writes into a temporary directory that it removes afterwards.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${SAM_SYNTH:-$here/build/tools/sam-synth/sam-synth}
count=${1:-60}
size=${2:-1000}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
pin=()
if command -v taskset >/dev/null; then pin=(taskset -c 0); fi
printf '%-10s %6s %9s %12s %14s\n' type maps seconds maps/min/core mean_px
for type in floorplan sketch satellite; do
  start=$(date +%s.%N)
  OPENCV_FOR_THREADS_NUM=1 "${pin[@]}" "$bin" --type "$type" --seed 0 --count "$count" --size "$size" \
      --out "$out/$type" -q > "$out/$type.csv"
  end=$(date +%s.%N)
  px=$(awk -F, 'NR>1 { s += ($7 > $8 ? $7 : $8); n++ } END { printf "%.0f", s / n }' "$out/$type.csv")
  awk -v t="$type" -v n="$count" -v a="$start" -v b="$end" -v px="$px" \
      'BEGIN { d = b - a; printf "%-10s %6d %9.2f %12.0f %14s\n", t, n, d, 60 * n / d, px }'
done
