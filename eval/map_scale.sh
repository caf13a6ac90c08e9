#!/bin/bash
# Map scale (issue 15 section 1).
#   eval/map_scale.sh native [BUILD]      the px/m of the generated training maps of the bundled floor-plan
#                                         and satellite models: the figures their cards' native_scale records
#   eval/map_scale.sh test [BUILD] [N]    the scale test (tests/cli/sam_read_scale_test.cpp) on N test
#                                         floor-plans (seeds 200000..; default 20) with the reads as given
#                                         beside it; the table goes to out/map_scale/scale_test.txt
# BUILD defaults to ../build. A map's px/m is its geotransform's pixel size (sam-synth records it in
# the GraphML: 1 / sqrt(|det|) of the pixel -> metre matrix).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
what=${1:-}
build=${2:-$here/../build}
out=$here/out/map_scale
mkdir -p "$out"

px_per_metre() {  # FOLDER...: median, range and count of the maps' px/m
    /usr/bin/python3 - "$@" <<'EOF'
import glob, math, re, statistics, sys
v = []
for d in sys.argv[1:]:
    for f in sorted(glob.glob(d + "/*.graphml")):
        g = [float(x) for x in re.search(r'key="g_geotransform">([^<]*)<', open(f).read()).group(1).split()]
        v.append(1 / math.sqrt(abs(g[1] * g[5] - g[2] * g[4])))
print("%d maps: median %.3f px/m, range %.3f-%.3f" % (len(v), statistics.median(v), min(v), max(v)))
EOF
}

case "$what" in
native)
    for spec in "floorplan 0 80 floorplan_node.pt, floorplan_edge.pt" "satellite 0 80 satellite_edge.pt (with TuasSouth1, 2)" \
                "floorplan 100000 10 tuning maps" "floorplan 200000 20 Table I test maps"; do
        set -- $spec
        "$build/tools/sam-synth/sam-synth" --type "$1" --seed "$2" --count "$3" --out "$out/$1-$2" --overwrite -q > /dev/null
        echo "$1 seeds $2-$(( $2 + $3 - 1 )) (${*:4}): $(px_per_metre "$out/$1-$2")"
    done
    ;;
test)
    n=${3:-20}
    # SAM_SCALE_TEST_ARGS="--road-model none" (say) passes options to every sam-read.
    SAM_SCALE_TEST_MAPS=$n SAM_SCALE_TEST_AS_GIVEN=1 SAM_SCALE_TEST_ERRORS=0.5,0.8,1.25,2 SAM_SCALE_TEST_REPORT="$out/scale_test.txt" \
        "$build/tests/cli/sam_read_scale_test" || echo "(the test failed: the table shows by how much)"
    cat "$out/scale_test.txt"
    ;;
*)
    echo "usage: eval/map_scale.sh native|test [BUILD] [N]" >&2
    exit 2
    ;;
esac
