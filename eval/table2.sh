#!/usr/bin/env bash
# The paper's Table II in simulation (SYSTEM.md section 5, docs/sim.md): navigation success
# (SR) and plan completion (PC), -HL (controller failures forgiven) and -Nav (every failure
# counts), on Easy / Medium / Hard routes of held-out test-seed worlds, for the rows
#   annotated SAM + GLN-Heu, annotated SAM + SLS, annotated SAM + SLS-Aug,
#   predicted floor-plan SAM (sam-read) + SLS / + SLS-Aug,
#   predicted sketch SAM (sam-read) + SLS / + SLS-Aug,
#   oracle localisation (isolates the behaviour controller).
# Run it through `make -C eval table2`. Variables:
#   BUILD    built tools (../build); MODELS: model folder (../models)
#   OUT      outputs (out/table2); FIRST: first world seed (200000, the test split)
#   EPISODES routes per difficulty and row (20); WORLDS: worlds read with sam-read (40)
#   JOBS     parallel processes (2); THREADS: LibTorch threads per sam-read (1)
# Writes OUT/table2.md (with the paper's figures beside ours and pictures of a few episodes)
# and prints it; logs on stderr. Exit 1 when a tool run fails.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
abspath() { realpath -m -- "$1"; }
BUILD=$(abspath "${BUILD:-$here/../build}")
MODELS=$(abspath "${MODELS:-$here/../models}")
OUT=$(abspath "${OUT:-out/table2}")
FIRST=${FIRST:-200000}
EPISODES=${EPISODES:-20}
WORLDS=${WORLDS:-40}
JOBS=${JOBS:-2}
THREADS=${THREADS:-1}
PYTHON=${PYTHON:-/usr/bin/python3}

log() { printf 'table2: %s\n' "$*" >&2; }
# shellcheck source=eval/tools.sh
. "$here/tools.sh"
find_sam_tools || exit 1
SAM_NAV=$(sam_tool sam-nav) || exit 1
export SAM_MODEL_DIR=$MODELS
export OMP_WAIT_POLICY=PASSIVE

mkdir -p "$OUT"/maps "$OUT"/pred "$OUT"/json "$OUT"/pictures
start=$(date +%s)

# 1. The worlds' floor-plan and sketch renderings with their annotations, one folder per seed
# (a seed the generator fails on is skipped, and sam-nav sim skips it too).
for type in floorplan sketch; do
    for ((i = 0; i < WORLDS; i++)); do
        seed=$((FIRST + i))
        dir="$OUT/maps/$type/$seed"
        [ -f "$dir/manifest.csv" ] && continue
        if ! "$SAM_SYNTH" -q --type "$type" --seed "$seed" --out "$dir" --overwrite >/dev/null; then
            log "sam-synth failed on $type seed $seed: skipped"
            rm -rf "$dir"
        fi
    done
done
log "renderings of $WORLDS worlds from seed $FIRST ready ($(($(date +%s) - start)) s)"

# 2. Predicted SAMs: sam-read on every rendering, destinations given (as a user gives them).
read_one() {
    local type=$1 png=$2
    local stem
    stem=$(basename "$png" .png)
    local out="$OUT/pred/$stem.graphml"
    [ -f "$out" ] && return 0
    "$SAM_READ" --type "$type" --threads "$THREADS" -q "$png" --destinations "${png%.png}.graphml" -o "$out"
}
export -f read_one
export SAM_READ OUT THREADS
for type in floorplan sketch; do
    ls "$OUT/maps/$type"/*/"$type"_*.png | xargs -P "$JOBS" -I{} bash -c "read_one $type {}"
done
log "predicted SAMs ready ($(($(date +%s) - start)) s)"
# Their map-reading quality, end to end, for the report.
for type in floorplan sketch; do
    args=()
    for png in "$OUT/maps/$type"/*/"$type"_*.png; do
        stem=$(basename "$png" .png)
        args+=("$OUT/pred/$stem.graphml" "${png%.png}.graphml")
    done
    "$SAM_EVAL" --json "${args[@]}" > "$OUT/json/read_$type.json"
done

# 3. Episodes: one sam-nav sim run per row and difficulty, JOBS at a time.
rows=(
    "annotated sls"
    "annotated sls-aug"
    "floorplan sls"
    "floorplan sls-aug"
    "sketch sls"
    "sketch sls-aug"
    "annotated oracle"
    "annotated gln-heu"
)
jobs_file="$OUT/json/jobs.txt"
: > "$jobs_file"
for row in "${rows[@]}"; do
    read -r sam loc <<<"$row"
    pred=()
    [ "$sam" != annotated ] && pred=(--predicted "$OUT/pred")
    for d in easy medium hard; do
        pics=()
        # Pictures of the headline row's episodes (route, true path, failures).
        [ "$sam $loc" = "sketch sls-aug" ] && pics=(--pictures "$OUT/pictures/$d")
        printf '%q ' "$SAM_NAV" sim --seed "$FIRST" --episodes "$EPISODES" --difficulty "$d" --sam "$sam" \
            "${pred[@]}" --localiser "$loc" "${pics[@]}" --json >> "$jobs_file"
        printf '> %q\n' "$OUT/json/${sam}_${loc}_$d.json" >> "$jobs_file"
    done
done
xargs -P "$JOBS" -d '\n' -I{} bash -c '{}' < "$jobs_file"
log "episodes done ($(($(date +%s) - start)) s)"

"$PYTHON" "$here/table2_report.py" "$OUT" "$EPISODES" "$(($(date +%s) - start))" > "$OUT/table2.md"
cat "$OUT/table2.md"
