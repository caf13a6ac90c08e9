# Sourced by eval/table1.sh, regression.sh, lomo_nodes.sh, lomo_roads.sh, bench_read.sh (bash): sets SAM_READ,
# SAM_EVAL, SAM_ANNOTATE and SAM_SYNTH to the tools under $BUILD, a build tree
# (tools/<tool>/<tool>) or a flat folder of binaries; logs with the caller's log() and returns 1
# when one is missing. ref_image finds a reference map's picture.
sam_tool() {
    local p
    for p in "$BUILD/tools/$1/$1" "$BUILD/$1"; do
        if [ -x "$p" ]; then printf '%s\n' "$p"; return 0; fi
    done
    log "no $1 under $BUILD: build first (scripts/build) or set BUILD"
    return 1
}
find_sam_tools() {
    SAM_READ=$(sam_tool sam-read) && SAM_EVAL=$(sam_tool sam-eval) &&
        SAM_ANNOTATE=$(sam_tool sam-annotate) && SAM_SYNTH=$(sam_tool sam-synth)
}
# The image beside a reference annotation DIR/NAME_graph.json: ref_image DIR NAME.
ref_image() {
    local e
    for e in jpeg jpg png; do
        if [ -f "$1/$2.$e" ]; then printf '%s\n' "$1/$2.$e"; return 0; fi
    done
    return 1
}
# Leave-one-map-out folds: FUNC MAP for each MAP, JOBS at a time (lomo_nodes.sh, lomo_roads.sh);
# then the manifest OUT/MANIFEST of OUT/pred/MAP.graphml against OUT/gt/MAP.graphml (absolute
# paths), failing on a fold that left no prediction.
#   run_folds JOBS FUNC MAP...      fold_manifest OUT MANIFEST MAP...
run_folds() {
    local jobs=$1 fn=$2 running=0 m
    shift 2
    for m in "$@"; do
        "$fn" "$m" &
        running=$((running + 1))
        if [ "$running" -ge "$jobs" ]; then
            wait -n
            running=$((running - 1))
        fi
    done
    wait
}
fold_manifest() {
    local out=$1 manifest=$2 m
    shift 2
    : > "$out/$manifest"
    for m in "$@"; do
        [ -f "$out/pred/$m.graphml" ] || { log "$m: no prediction (see $out/logs)"; return 1; }
        printf '%s,%s,%s\n' "$(realpath "$out/pred/$m.graphml")" "$(realpath "$out/gt/$m.graphml")" "$m" >> "$out/$manifest"
    done
}
