#!/usr/bin/env bash
# CI regression gate: runs sam-read with the bundled default models on a small fixed validation
# set and gates the figures with sam-eval --min-precision/--min-recall, per map type and source,
# with the thresholds of eval/regression_thresholds.txt. scripts/test (the README test command,
# what .ci/run runs) calls it after ctest. eval/README.md documents it.
#
#   eval/regression.sh [--build DIR] [--ref DIR] [--shared DIR] [--models DIR] [--thresholds FILE] [--out DIR]
#   eval/regression.sh --suggest MARGIN > eval/regression_thresholds.txt   (re-measure, no gate)
#
# Sets (fixed): sketch-ref (reference COM2_L3, ICUBE_L3), sketch-synth (sam-synth sketch seeds
# 200000-200004), floorplan-synth (floor-plan seeds 200000-200004), satellite-ref (reference
# TuasSouth3), floorplan-real (the real plans of annotations/manifest.csv, images under the
# shared folder --shared, default two levels above --ref, read with --type floorplan), and nav-easy
# (sam-nav sim: 8 easy routes, annotated SAMs, the SLS-Aug GLN). A set is skipped, saying why, when
# its maps, its type's models or its thresholds are missing. Per map two sam-read runs: the whole read (scored end-to-end: tasks A,
# e2e-B, e2e-C) and edges on the annotated nodes (the paper's protocol: tasks B, C).
# Summary on stderr. Exit 0 all gates passed, 1 a tool failed, 2 usage, 3 a threshold was missed.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/.." && pwd)

usage() { sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
BUILD=$repo/build
MODELS=$repo/models
THRESHOLDS=$here/regression_thresholds.txt
REF=${SAM_REFERENCE_DIR:-}
SHARED=
OUT=
SUGGEST=
THREADS=${THREADS:-2}
while [ $# -gt 0 ]; do
    case $1 in
    --build) BUILD=$2; shift 2 ;;
    --ref) REF=$2; shift 2 ;;
    --shared) SHARED=$2; shift 2 ;;
    --models) MODELS=$2; shift 2 ;;
    --thresholds) THRESHOLDS=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --suggest) SUGGEST=$2; shift 2 ;;
    -h | --help) usage ;;
    *) echo "regression: unknown argument $1" >&2; usage ;;
    esac
done
# Where the tests look for the reference maps (the build's SAM_REFERENCE_DIR), else ../shared.
if [ -z "$REF" ] && [ -f "$BUILD/CMakeCache.txt" ]; then
    REF=$(sed -n 's/^SAM_REFERENCE_DIR:PATH=//p' "$BUILD/CMakeCache.txt")
fi
REF=${REF:-$repo/../shared/data/reference}
# The shared folder whose data/ holds the annotated real plans' images (floorplan-real).
SHARED=${SHARED:-$(dirname "$(dirname "$REF")")}

log() { printf 'regression: %s\n' "$*" >&2; }

# shellcheck source=eval/tools.sh
. "$(dirname "$0")/tools.sh"
find_sam_tools || exit 1
if [ -z "$SUGGEST" ] && [ ! -f "$THRESHOLDS" ]; then log "no thresholds file $THRESHOLDS"; exit 2; fi

export SAM_MODEL_DIR=$MODELS
export OMP_WAIT_POLICY=PASSIVE

if [ -z "$OUT" ]; then
    OUT=$(mktemp -d "${TMPDIR:-/tmp}/sam-regression.XXXXXX")
    trap 'rm -rf "$OUT"' EXIT
fi
mkdir -p "$OUT"

# Thresholds of a set as sam-eval arguments, from lines "SET TASK MIN_PRECISION MIN_RECALL"
# ('-' = no gate); MODE paper takes tasks B and C, end-to-end A, e2e-B and e2e-C, nodes A.
gates() { # SET MODE
    awk -v set="$1" -v mode="$2" '
        /^[[:space:]]*(#|$)/ { next }
        $1 == set {
            t = $2
            if (mode == "paper" && t != "B" && t != "C") next
            if (mode == "nodes" && t != "A") next
            if (mode == "end-to-end") { if (t == "A") {} else if (t ~ /^e2e-[BC]$/) t = substr(t, 5); else next }
            if ($3 != "-") p = p (p == "" ? "" : ",") t "=" $3
            if ($4 != "-") r = r (r == "" ? "" : ",") t "=" $4
        }
        END {
            if (p != "") printf "--min-precision\n%s\n", p
            if (r != "") printf "--min-recall\n%s\n", r
        }' "$THRESHOLDS"
}

# The figures of a sam-eval --json report, one "SET TASK P R tp pred ann" line per task.
figures() { # SET MODE JSON
    /usr/bin/python3 -c '
import json, sys
s, mode, path = sys.argv[1:]
tot = json.load(open(path))["total"]
tasks = {"paper": [("B", "B"), ("C", "C")], "nodes": [("A", "A")],
         "end-to-end": [("A", "A"), ("e2e-B", "B"), ("e2e-C", "C")]}[mode]
for name, key in tasks:
    c = tot[key]
    print(s, name, "%.3f" % c["precision"], "%.3f" % c["recall"], c["tp"], c["predicted"], c["annotated"])
' "$1" "$2" "$3"
}

# Writes OUT/SET/maps.tsv: name, image, ground truth; returns 1 (with a message) when absent.
prepare() { # SET
    local set=$1 d=$OUT/$1 name img e
    mkdir -p "$d/gt" "$d/pred"
    : > "$d/maps.tsv"
    case $set in
    *-synth)
        "$SAM_SYNTH" -q -t "${set%-synth}" -s 200000 -n 5 -o "$d/data" --overwrite > /dev/null
        tail -n +2 "$d/data/manifest.csv" | while IFS=, read -r image graphml _; do
            printf '%s\t%s\t%s\n' "${image%.png}" "$d/data/$image" "$d/data/$graphml"
        done > "$d/maps.tsv" ;;
    sketch-ref | satellite-ref)
        local sub=hand_drawn names="COM2_L3 ICUBE_L3"
        if [ "$set" = satellite-ref ]; then sub=satmap; names=TuasSouth3; fi
        for name in $names; do
            img=
            for e in png jpg jpeg; do if [ -f "$REF/$sub/$name.$e" ]; then img=$REF/$sub/$name.$e; fi; done
            if [ ! -f "$REF/$sub/${name}_graph.json" ] || [ -z "$img" ]; then
                log "SKIP $set: reference map $name not found under $REF/$sub"
                return 1
            fi
            "$SAM_ANNOTATE" import "$REF/$sub/${name}_graph.json" --type "${set%-ref}" -o "$d/gt/$name.graphml" --overwrite
            printf '%s\t%s\t%s\n' "$name" "$img" "$d/gt/$name.graphml" >> "$d/maps.tsv"
        done ;;
    floorplan-real)
        # annotations/manifest.csv: annotation,image (the image under SHARED); every map or none
        local ann
        while IFS=, read -r ann img; do
            [ -n "$ann" ] || continue
            if [ ! -f "$SHARED/$img" ]; then
                log "SKIP $set: image $SHARED/$img of annotations/$ann not found"
                return 1
            fi
            printf '%s\t%s\t%s\n' "${ann%.graphml}" "$SHARED/$img" "$repo/annotations/$ann" >> "$d/maps.tsv"
        done < <(tail -n +2 "$repo/annotations/manifest.csv") ;;
    esac
}

status=0
gated=0
summary=()
misses=()
t_start=$(date +%s)
for set in sketch-ref sketch-synth floorplan-synth satellite-ref floorplan-real; do
    type=${set%-*}
    # What the type's models allow: both, the whole read and the paper's protocol; an edge model
    # alone, the paper's protocol (B, C); a node model alone, the nodes (A).
    modes=
    if [ -f "$MODELS/${type}_node.pt" ] && [ -f "$MODELS/${type}_edge.pt" ]; then
        modes="end-to-end paper"
    elif [ -f "$MODELS/${type}_edge.pt" ]; then
        modes=paper
        log "$set: no node model $MODELS/${type}_node.pt: tasks A, e2e-B, e2e-C not gated"
    elif [ -f "$MODELS/${type}_node.pt" ]; then
        modes=nodes
        log "$set: no edge model $MODELS/${type}_edge.pt: only task A gated"
    else
        log "SKIP $set: no $type model ($MODELS/${type}_node.pt, ${type}_edge.pt)"
        summary+=("$set: skipped (no $type model)")
        continue
    fi
    if [ -z "$SUGGEST" ] && ! grep -Eq "^[[:space:]]*${set}[[:space:]]" "$THRESHOLDS"; then
        log "SKIP $set: no thresholds in $THRESHOLDS (measure them with --suggest)"
        summary+=("$set: skipped (no thresholds)")
        continue
    fi
    if ! prepare "$set"; then
        summary+=("$set: skipped (reference maps absent)")
        continue
    fi
    d=$OUT/$set
    gated=$((gated + 1))
    ok=1
    for mode in $modes; do : > "$d/$mode.csv"; done
    while IFS=$'\t' read -r name img gt; do
        for mode in $modes; do
            case $mode in
            end-to-end) args=(--destinations "$gt") ;;
            paper) args=(--nodes-from "$gt") ;;
            nodes) args=(--stage nodes --destinations "$gt") ;;
            esac
            if ! "$SAM_READ" -q --type "$type" --threads "$THREADS" "${args[@]}" "$img" \
                    -o "$d/pred/$name.$mode.graphml" --overwrite < /dev/null; then
                log "FAIL $set: sam-read ${args[*]} failed on $img"
                ok=0
                continue
            fi
            echo "$d/pred/$name.$mode.graphml,$gt,$name" >> "$d/$mode.csv"
        done
    done < "$d/maps.tsv"
    if [ "$ok" = 0 ]; then
        status=1
        summary+=("$set: FAILED (sam-read error)")
        continue
    fi
    for mode in $modes; do
        mapfile -t g < <(if [ -z "$SUGGEST" ]; then gates "$set" "$mode"; fi)
        rc=0
        "$SAM_EVAL" -q --json --edges "$([ "$mode" = paper ] && echo paper || echo end-to-end)" --manifest "$d/$mode.csv" ${g[@]+"${g[@]}"} \
            > "$d/$mode.json" 2> "$d/$mode.log" || rc=$?
        if [ "$rc" -ne 0 ] && [ "$rc" -ne 3 ]; then
            log "FAIL $set ($mode): sam-eval exit $rc: $(cat "$d/$mode.log")"
            status=1
            continue
        fi
        while read -r s task p r tp pred ann; do
            summary+=("$(printf '%-16s %-6s P %s  R %s  (%s tp, %s predicted, %s annotated)' \
                "$s" "$task" "$p" "$r" "$tp" "$pred" "$ann")")
            if [ -n "$SUGGEST" ]; then printf '%s %s %s %s\n' "$s" "$task" "$p" "$r" >> "$OUT/measured.txt"; fi
        done < <(figures "$set" "$mode" "$d/$mode.json")
        if [ "$rc" -eq 3 ]; then
            # sam-eval names the task, figure and threshold; say which set and protocol.
            mapfile -t m < <(/usr/bin/python3 -c '
import json, sys
for f in json.load(open(sys.argv[3]))["thresholds"]["failures"]:
    print("MISS %s (%s, %s): %s" % (sys.argv[1], sys.argv[2], sys.argv[4], f))
' "$set" "$type" "$d/$mode.json" "$mode")
            [ "${#m[@]}" -gt 0 ] || m=("MISS $set ($type, $mode): sam-eval exit 3, report $d/$mode.json")
            for line in "${m[@]}"; do log "$line"; done
            misses+=("${m[@]}")
            if [ "$status" = 0 ]; then status=3; fi
        fi
    done
done

# Navigation (sam-nav sim): a few easy routes on test-seed worlds, annotated SAMs, the bundled
# SLS-Aug GLN closing the loop. Line "nav-easy sim MIN_SR_NAV MIN_PC_NAV" in the thresholds.
sets_total=6
if [ ! -f "$MODELS/gln_sls_aug.gln" ]; then
    log "SKIP nav-easy: no GLN model $MODELS/gln_sls_aug.gln"
    summary+=("nav-easy: skipped (no GLN model)")
elif [ -z "$SUGGEST" ] && ! grep -Eq "^[[:space:]]*nav-easy[[:space:]]" "$THRESHOLDS"; then
    log "SKIP nav-easy: no thresholds in $THRESHOLDS (measure them with --suggest)"
    summary+=("nav-easy: skipped (no thresholds)")
elif ! SAM_NAV=$(sam_tool sam-nav); then
    status=1
    summary+=("nav-easy: FAILED (no sam-nav)")
elif ! "$SAM_NAV" -q sim --seed 200000 --episodes 8 --difficulty easy --sam annotated --localiser sls-aug \
        --model "$MODELS/gln_sls_aug.gln" --json > "$OUT/nav-easy.json" < /dev/null; then
    log "FAIL nav-easy: sam-nav sim failed"
    status=1
    summary+=("nav-easy: FAILED (sam-nav sim error)")
else
    gated=$((gated + 1))
    read -r sr pc n < <(/usr/bin/python3 -c '
import json, sys
j = json.load(open(sys.argv[1]))
print("%.3f %.3f %d" % (j["sr_nav"], j["pc_nav"], j["episodes"]))' "$OUT/nav-easy.json")
    summary+=("$(printf '%-16s %-6s SR-Nav %s  PC-Nav %s  (%s episodes)' nav-easy sim "$sr" "$pc" "$n")")
    if [ -n "$SUGGEST" ]; then
        printf '%s %s %s %s\n' nav-easy sim "$sr" "$pc" >> "$OUT/measured.txt"
    else
        read -r min_sr min_pc < <(awk '$1 == "nav-easy" && $2 == "sim" { print $3, $4 }' "$THRESHOLDS")
        for pair in "SR-Nav $sr ${min_sr:--}" "PC-Nav $pc ${min_pc:--}"; do
            read -r what got want <<<"$pair"
            if [ "$want" != - ] && awk -v g="$got" -v w="$want" 'BEGIN { exit !(g < w) }'; then
                m="MISS nav-easy (sam-nav sim, annotated SAM, sls-aug): $what $got < $want"
                log "$m"
                misses+=("$m")
                if [ "$status" = 0 ]; then status=3; fi
            fi
        done
    fi
fi

{
    echo "regression: summary ($(($(date +%s) - t_start)) s; models $MODELS; thresholds $THRESHOLDS)"
    for line in "${summary[@]}"; do echo "  $line"; done
    for line in ${misses[@]+"${misses[@]}"}; do echo "  $line"; done
} >&2

if [ -n "$SUGGEST" ]; then
    # Thresholds: today's figures less MARGIN, rounded down to 0.01.
    echo "# set task min_precision min_recall: measured by eval/regression.sh --suggest $SUGGEST on $(date -u +%F)"
    if [ -f "$OUT/measured.txt" ]; then awk -v m="$SUGGEST" '{
        p = int(($3 - m) * 100) / 100; r = int(($4 - m) * 100) / 100
        printf "%-16s %-6s %.2f %.2f   # measured %s %s\n", $1, $2, (p < 0 ? 0 : p), (r < 0 ? 0 : r), $3, $4 }' "$OUT/measured.txt"; fi
    exit "$status"
fi
case $status in
0) log "PASSED ($gated of $sets_total sets gated$([ "$gated" -lt "$sets_total" ] && echo ", $((sets_total - gated)) skipped"))" ;;
3) log "FAILED: ${#misses[@]} threshold(s) missed" ;;
*) log "FAILED: a tool failed" ;;
esac
exit "$status"
