#!/usr/bin/env bash
# Peak memory and time of a whole sam-read (nodes, edges, post-processing; bundled sketch models)
# against the map's size (issue 16, "Memory"): one generated sketch resampled so that its longer
# side is 1000, 2000, 4000 and 8000 px, each read once, peak resident memory from GNU time.
# Then the limit: a 20000 x 20000 PNG (1.2 MB on disk) must be refused from its header, at once
# and with little memory (docs/tools.md, Limits).
#   eval/bench_memory.sh [SIZES]     (default "1000 2000 4000 8000")
# Environment: BUILD (default build), THREADS (default 1; the figures grow a little with more).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${BUILD:-$here/build}
THREADS=${THREADS:-1}
SIZES=${1:-1000 2000 4000 8000}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
log() { printf 'bench_memory: %s\n' "$*" >&2; }
# shellcheck source=eval/tools.sh
. "$here/eval/tools.sh"
read_tool=$(sam_tool sam-read) || exit 1
synth=$(sam_tool sam-synth) || exit 1
[ -x /usr/bin/time ] || { log "needs GNU time (/usr/bin/time, Debian package 'time')"; exit 1; }
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$synth" -t sketch -s 200000 -o "$tmp" > /dev/null
base="$tmp/sketch_200000.png"

printf '%-8s %-13s %8s %10s %12s %8s\n' "side" "pixels" "Mpx" "seconds" "peak MB" "B/px"
for side in $SIZES; do
    "$py" - "$base" "$tmp/map_$side.png" "$side" <<'PY'
import sys
from PIL import Image
im = Image.open(sys.argv[1]).convert("RGB")
side = int(sys.argv[3])
w, h = im.size
f = side / max(w, h)
im.resize((round(w * f), round(h * f)), Image.BILINEAR).save(sys.argv[2])
print(round(w * f), round(h * f), file=open(sys.argv[2] + ".size", "w"))
PY
    read -r w h < "$tmp/map_$side.png.size"
    /usr/bin/time -f '%e %M' -o "$tmp/time" "$read_tool" --type sketch --threads "$THREADS" "$tmp/map_$side.png" \
        -o "$tmp/out_$side.graphml" 2> "$tmp/err" || { log "$side px: read failed: $(cat "$tmp/err")"; exit 1; }
    read -r secs kb < "$tmp/time"
    awk -v s="$side" -v w="$w" -v h="$h" -v t="$secs" -v kb="$kb" 'BEGIN {
        px = w * h; printf "%-8s %-13s %8.1f %10.2f %12.0f %8.1f\n", s, w "x" h, px / 1e6, t, kb / 1024, kb * 1024 / px }'
done

# The refusal: a PNG whose header says 20000 x 20000.
"$py" - "$tmp/huge.png" <<'PY'
import sys, zlib, struct
w = h = 20000
raw = zlib.compress(b"".join(b"\x00" + b"\xff" * w for _ in range(h)), 9)
def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
open(sys.argv[1], "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)) +
                              chunk(b"IDAT", raw) + chunk(b"IEND", b""))
PY
set +e
/usr/bin/time -f '%e %M' -o "$tmp/time" "$read_tool" --type sketch "$tmp/huge.png" -o "$tmp/huge.graphml" 2> "$tmp/err"
rc=$?
set -e
read -r secs kb < <(tail -n 1 "$tmp/time")
printf '20000x20000 PNG (%s KB on disk): exit %d in %.2f s, peak %.0f MB: %s\n' "$(( $(stat -c %s "$tmp/huge.png") / 1024 ))" \
    "$rc" "$secs" "$(awk -v k="$kb" 'BEGIN{print k/1024}')" "$(head -n 1 "$tmp/err")"
[ "$rc" -eq 1 ] || { log "the 400 Mpx map was not refused with exit 1"; exit 1; }
