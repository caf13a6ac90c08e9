#!/usr/bin/env bash
# Reproduces the layout of the paper's Table I on validation data (SYSTEM.md section 4):
# (A) nodes, (B) edges and (C) edges + behaviour with the paper's protocol (edges predicted on
# the annotated nodes), plus an end-to-end row (predicted nodes and edges), for the three map
# types, with the bundled default models. Run it through `make -C eval table1`; eval/README.md
# documents the split and the variables:
#   BUILD   built tools: a build tree (tools/<tool>/<tool>) or a flat folder of binaries (../build)
#   REF     reference maps (../../shared/data/reference, or $SAM_REFERENCE_DIR)
#   MODELS  model folder, <type>_node.pt and <type>_edge.pt (../models)
#   SHARED  the shared data folder whose data/ holds the images of annotations/manifest.csv
#           (../../shared); the floorplan-real column reads them with --type floorplan
#   OUT     outputs (out/table1); THREADS: LibTorch threads per sam-read (2)
#   COLUMNS_RUN  the columns to run (all: sketch floorplan satellite floorplan-real); the others
#           say "not run"
# Relative paths are taken from the current directory (eval/ under make -C eval).
# Writes OUT/table1.md and prints the table on stdout; logs on stderr. Exit 1 when a tool run
# failed (the report still says which); missing reference maps or models only skip their cells.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)

abspath() { realpath -m -- "$1"; }
BUILD=$(abspath "${BUILD:-$here/../build}")
REF=$(abspath "${REF:-${SAM_REFERENCE_DIR:-$here/../../shared/data/reference}}")
SHARED=$(abspath "${SHARED:-$here/../../shared}")
ANNOTATIONS=$here/../annotations
MODELS=$(abspath "${MODELS:-$here/../models}")
OUT=$(abspath "${OUT:-out/table1}")
THREADS=${THREADS:-2}
COLUMNS_RUN=${COLUMNS_RUN:-sketch floorplan satellite floorplan-real}
PYTHON=${PYTHON:-/usr/bin/python3}

# The split (documented in eval/README.md; keep the two in step).
SKETCH_MAPS="COM2_L3 ICUBE_L3"
SATELLITE_MAPS="TuasSouth3"
FLOORPLAN_SEED=200000 # test seeds, datasets/README.md
FLOORPLAN_COUNT=${FLOORPLAN_COUNT:-20}

log() { printf 'table1: %s\n' "$*" >&2; }

# shellcheck source=eval/tools.sh
. "$(dirname "$0")/tools.sh"
find_sam_tools || exit 1

# The bundled models are looked up by --type in $SAM_MODEL_DIR first: point it at MODELS so the
# figures belong to the model files the report describes.
export SAM_MODEL_DIR=$MODELS
# Under oversubscribed cores, spinning OpenMP workers waste the time slices of the others.
export OMP_WAIT_POLICY=PASSIVE

mkdir -p "$OUT"
printf 'type\tstatus\tmessage\n' > "$OUT/columns.tsv"
printf 'type\tmap\trun\tseconds\trc\n' > "$OUT/runs.tsv"
failed=0

column_status() { printf '%s\t%s\t%s\n' "$1" "$2" "$3" >> "$OUT/columns.tsv"; }

# Writes OUT/TYPE/maps.tsv (name, image, ground truth) for the reference maps of a column.
prepare_reference() { # TYPE SUBDIR NAMES...
    local type=$1 dir=$REF/$2 name img n=0
    shift 2
    : > "$OUT/$type/maps.tsv"
    for name in "$@"; do
        if [ ! -f "$dir/${name}_graph.json" ] || ! img=$(ref_image "$dir" "$name"); then
            log "$type: reference map $name not found under $dir: left out"
            printf '%s ' "$name" >> "$OUT/$type/missing.txt"
            continue
        fi
        "$SAM_ANNOTATE" import "$dir/${name}_graph.json" --type "$type" -o "$OUT/$type/gt/$name.graphml" --overwrite
        printf '%s\t%s\t%s\n' "$name" "$img" "$OUT/$type/gt/$name.graphml" >> "$OUT/$type/maps.tsv"
        n=$((n + 1))
    done
    [ "$n" -gt 0 ]
}

prepare_floorplans() {
    local d=$OUT/floorplan/data
    "$SAM_SYNTH" -q -t floorplan -s "$FLOORPLAN_SEED" -n "$FLOORPLAN_COUNT" -o "$d" --overwrite > /dev/null
    # manifest.csv: image,graphml,... (file names relative to the folder)
    tail -n +2 "$d/manifest.csv" | while IFS=, read -r image graphml _; do
        printf '%s\t%s\t%s\n' "${image%.png}" "$d/$image" "$d/$graphml"
    done > "$OUT/floorplan/maps.tsv"
}

# The project's real annotated plans (annotations/manifest.csv: annotation,image with the image
# under SHARED); a map whose image is absent is left out with a message.
prepare_real() {
    local n=0 ann img
    : > "$OUT/floorplan-real/maps.tsv"
    while IFS=, read -r ann img; do
        [ -n "$ann" ] || continue
        if [ ! -f "$SHARED/$img" ]; then
            log "floorplan-real: image $SHARED/$img of annotations/$ann not found: left out"
            printf '%s ' "${ann%.graphml}" >> "$OUT/floorplan-real/missing.txt"
            continue
        fi
        printf '%s\t%s\t%s\n' "${ann%.graphml}" "$SHARED/$img" "$(abspath "$ANNOTATIONS/$ann")" >> "$OUT/floorplan-real/maps.tsv"
        n=$((n + 1))
    done < <(tail -n +2 "$ANNOTATIONS/manifest.csv")
    [ "$n" -gt 0 ]
}

# The map type a column reads with (sam-read --type and the model files).
column_type() { case $1 in floorplan-real) echo floorplan ;; *) echo "$1" ;; esac; }

# One timed sam-read run; records OUT/runs.tsv and, on success, a line of OUT/TYPE/RUN.csv
# (sam-eval --manifest: PRED,GT,NAME).
read_map() { # TYPE NAME RUN IMAGE GT ARGS...
    local type=$1 name=$2 run=$3 img=$4 gt=$5 t0 t1 rc=0
    shift 5
    local pred=$OUT/$type/pred/$name.$run.graphml
    t0=$(date +%s.%N)
    "$SAM_READ" --type "$(column_type "$type")" --threads "$THREADS" "$@" "$img" -o "$pred" --overwrite \
        < /dev/null 2> "$OUT/$type/logs/$name.$run.log" || rc=$?
    t1=$(date +%s.%N)
    printf '%s\t%s\t%s\t%.3f\t%s\n' "$type" "$name" "$run" "$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')" "$rc" >> "$OUT/runs.tsv"
    if [ "$rc" -ne 0 ]; then
        log "$type $name ($run): sam-read failed (exit $rc), see $OUT/$type/logs/$name.$run.log"
        failed=1
        return 0
    fi
    printf '%s,%s,%s\n' "$pred" "$gt" "$name" >> "$OUT/$type/$run.csv"
}

# The diff overlay of one prediction against its ground truth.
draw_diff() { # TYPE NAME RUN IMAGE GT EDGE_MODE
    local pred=$OUT/$1/pred/$2.$3.graphml title="$2: (B)/(C), edges on the annotated nodes"
    [ -f "$pred" ] || return 0
    [ "$3" = E ] && title="$2: end-to-end"
    "$SAM_ANNOTATE" draw "$4" "$pred" --diff "$5" --edges "$6" --title "$title" \
        -o "$OUT/$1/draw/$2.$3.png" --overwrite < /dev/null 2>> "$OUT/$1/logs/draw.log" ||
        { log "$1 $2: drawing $3 failed, see $OUT/$1/logs/draw.log"; failed=1; }
}

run_column() { # COLUMN (a map type, or floorplan-real)
    local type=$1 name img gt have_node=0 have_edge=0 run mtype
    mtype=$(column_type "$1")
    rm -rf "${OUT:?}/$type"
    mkdir -p "$OUT/$type/gt" "$OUT/$type/pred" "$OUT/$type/logs" "$OUT/$type/draw"
    case $type in
    sketch)
        # shellcheck disable=SC2086 # the list splits into names
        if ! prepare_reference sketch hand_drawn $SKETCH_MAPS; then
            log "sketch: no reference sketches under $REF/hand_drawn: column skipped"
            column_status sketch skip "reference maps absent ($REF/hand_drawn)"
            return 0
        fi ;;
    satellite)
        if ! prepare_reference satellite satmap $SATELLITE_MAPS; then
            log "satellite: no reference satellite maps under $REF/satmap: column skipped"
            column_status satellite skip "reference maps absent ($REF/satmap)"
            return 0
        fi ;;
    floorplan) prepare_floorplans ;;
    floorplan-real)
        if ! prepare_real; then
            log "floorplan-real: no annotated plan's image under $SHARED: column skipped"
            column_status floorplan-real skip "map images absent ($SHARED/data)"
            return 0
        fi ;;
    esac
    [ -f "$MODELS/${mtype}_node.pt" ] && have_node=1
    [ -f "$MODELS/${mtype}_edge.pt" ] && have_edge=1
    [ "$have_node" = 1 ] || log "$type: no node model $MODELS/${mtype}_node.pt: (A) and end-to-end say 'no model'"
    [ "$have_edge" = 1 ] || log "$type: no edge model $MODELS/${mtype}_edge.pt: (B), (C) and end-to-end say 'no model'"
    if [ "$have_node" = 0 ] && [ "$have_edge" = 0 ]; then
        column_status "$type" nomodel "no model in $MODELS"
        return 0
    fi
    if [ -s "$OUT/$type/missing.txt" ]; then
        column_status "$type" ok "left out (not found under $([ "$type" = floorplan-real ] && echo "$SHARED" || echo "$REF")): $(cat "$OUT/$type/missing.txt")"
    else
        column_status "$type" ok ""
    fi
    log "$type: reading $(wc -l < "$OUT/$type/maps.tsv") maps"
    while IFS=$'\t' read -r name img gt; do
        if [ "$have_node" = 1 ]; then
            read_map "$type" "$name" A "$img" "$gt" --stage nodes --destinations "$gt"
        fi
        if [ "$have_edge" = 1 ]; then
            read_map "$type" "$name" B "$img" "$gt" --nodes-from "$gt"
            draw_diff "$type" "$name" B "$img" "$gt" paper
        fi
        if [ "$have_node" = 1 ] && [ "$have_edge" = 1 ]; then
            read_map "$type" "$name" E "$img" "$gt" --destinations "$gt"
            draw_diff "$type" "$name" E "$img" "$gt" end-to-end
        fi
    done < "$OUT/$type/maps.tsv"
    # Micro-averaged counts over the column's maps. A: the nodes run; B/C: the paper protocol
    # (edges compared by node id); E: end-to-end (edges carried through the node matching).
    for run in A B E; do
        [ -s "$OUT/$type/$run.csv" ] || continue
        local mode=end-to-end
        [ "$run" = B ] && mode=paper
        "$SAM_EVAL" --json --edges "$mode" --manifest "$OUT/$type/$run.csv" > "$OUT/$type/$run.json" \
            2> "$OUT/$type/logs/eval.$run.log" ||
            { log "$type: sam-eval ($run) failed, see $OUT/$type/logs/eval.$run.log"; failed=1; rm -f "$OUT/$type/$run.json"; }
    done
}

for type in $COLUMNS_RUN; do run_column "$type"; done

"$PYTHON" "$here/table1_report.py" --out "$OUT" --models "$MODELS" --ref "$REF" \
    --split "sketch=$SKETCH_MAPS" --split "satellite=$SATELLITE_MAPS" \
    --split "floorplan=sam-synth -t floorplan -s $FLOORPLAN_SEED -n $FLOORPLAN_COUNT" \
    --split "floorplan-real=$(tail -n +2 "$ANNOTATIONS/manifest.csv" | cut -d, -f1 | sed 's/\.graphml$//' | paste -sd ' ' -)" \
    --threads "$THREADS" --tool "$SAM_READ"
log "report: $OUT/table1.md"
exit "$failed"
