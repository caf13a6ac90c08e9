#!/usr/bin/env bash
# The batch recipes of docs/batch.md run as documented (issue 12): examples/batch/Makefile with
# make -j2 and examples/batch/parallel.sh (GNU parallel, local) on three generated sketches;
# both write every SAM, the same bytes as each other, and a second run does no work.
#   batch_recipes_test.sh TOOLS_DIR SOURCE_DIR SCRATCH
set -euo pipefail
tools=$1 src=$2 work=$3
fail() { echo "batch_recipes_test: $*" >&2; exit 1; }
command -v parallel > /dev/null || { echo "batch_recipes_test: GNU parallel not installed (scripts/install-deps installs it): skipped" >&2; exit 77; }
rm -rf "$work"; mkdir -p "$work"
"$tools/sam-synth/sam-synth" -q -t sketch -s 200000 -n 3 -o "$work/scans" > /dev/null
rm -f "$work"/scans/*_mask.png
export SAM_READ=$tools/sam-read/sam-read
make -s -C "$src/examples/batch" -j2 MAPS="$work/scans/*.png" TYPE=sketch OUT="$work/make" SAM_READ="$SAM_READ" \
    || fail "make failed"
[ "$(ls "$work/make" | wc -l)" -eq 3 ] || fail "make wrote $(ls "$work/make" | wc -l) SAMs, not 3"
again=$(make -C "$src/examples/batch" -j2 MAPS="$work/scans/*.png" TYPE=sketch OUT="$work/make" SAM_READ="$SAM_READ")
grep -q "Nothing to be done" <<< "$again" || fail "a second make read maps again: $again"
ls "$work"/scans/*.png | JOBS=2 CHUNK=2 sh "$src/examples/batch/parallel.sh" "$work/parallel" sketch || fail "parallel.sh failed"
for f in "$work"/make/*.graphml; do
    cmp -s "$f" "$work/parallel/$(basename "$f")" || fail "$(basename "$f"): make and parallel.sh differ"
done
touch -d '2000-01-01' "$work"/parallel/*.graphml
ls "$work"/scans/*.png | JOBS=2 CHUNK=2 sh "$src/examples/batch/parallel.sh" "$work/parallel" sketch || fail "second parallel.sh failed"
[ -z "$(find "$work/parallel" -name '*.graphml' -newermt '2001-01-01')" ] || fail "a second parallel.sh rewrote finished SAMs"
# A bad map: named, the others still read, a non-zero exit.
printf 'broken' > "$work/scans/zz_bad.png"
rm -rf "$work/parallel"
if ls "$work"/scans/*.png | JOBS=2 CHUNK=2 sh "$src/examples/batch/parallel.sh" "$work/parallel" sketch 2> "$work/err"; then
    fail "parallel.sh exited 0 with a broken map"
fi
grep -q "zz_bad.png: not an image" "$work/err" || fail "the broken map is not named: $(cat "$work/err")"
[ "$(ls "$work/parallel" | wc -l)" -eq 3 ] || fail "with a broken map parallel.sh wrote $(ls "$work/parallel" | wc -l) SAMs, not 3"
rm -rf "$work"
echo "batch_recipes_test: ok"
