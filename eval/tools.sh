# Sourced by eval/table1.sh, regression.sh, lomo_nodes.sh, bench_read.sh (bash): sets SAM_READ,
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
