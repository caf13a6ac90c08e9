#!/bin/sh
# Reads every map named on stdin (one path a line) into OUT/<stem>.graphml with GNU parallel:
# the list is cut into chunks of CHUNK maps, each read by one `sam-read --manifest -` batch
# process (the models load once per chunk), JOBS at a time. Restartable: finished SAMs are
# skipped (--skip-existing). docs/batch.md.
#   ls scans/*.png | sh examples/batch/parallel.sh OUT [TYPE]
# Environment: SAM_READ (default sam-read), JOBS (default 2), CHUNK (default 50), and
# PARALLEL_HOSTS to spread the chunks over other machines (GNU parallel --sshlogin, e.g.
# "2/host1,2/host2,:"; the maps and OUT must have the same paths there, e.g. on NFS, and
# sam-read must be installed on each). Exit: 0 when every map was read, else the number of
# chunks with a failed map (GNU parallel's count; each failure is named on stderr).
set -eu
OUT=${1:?usage: parallel.sh OUT [TYPE] < list}
TYPE=${2:-floorplan}
SAM_READ=${SAM_READ:-sam-read}
JOBS=${JOBS:-2}
CHUNK=${CHUNK:-50}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
hosts=
[ -n "${PARALLEL_HOSTS:-}" ] && hosts="--sshlogin $PARALLEL_HOSTS --workdir $(pwd)"
# shellcheck disable=SC2086
exec parallel --will-cite --pipe -N "$CHUNK" -j "$JOBS" $hosts \
    "$SAM_READ" -q --threads 1 --type "$TYPE" --out-dir "$OUT" --skip-existing --manifest -
