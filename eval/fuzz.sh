#!/usr/bin/env bash
# Runs every libFuzzer target of fuzz/ (issue 16) and prints what each did.
usage() {
  cat <<'EOF'
Usage: eval/fuzz.sh [SECONDS] [TARGET...]

Configures and builds build-fuzz (clang, SAM_FUZZ=ON, SAM_WITH_TORCH=OFF) when needed, makes
the seed corpora under eval/out/fuzz/ (real files: ../shared/data/reference, annotations/,
examples/, models/, sam-synth output, the osmnx test data; plus fuzz/seeds/), then runs each
target for SECONDS (default 1000) with -timeout=10 -rss_limit_mb=2048, leak detection on, and
a dictionary for the XML and JSON parsers. Prints a table: executions, crashes, leaks,
timeouts, out-of-memory, corpus size. Findings are kept in eval/out/fuzz/<target>/artifacts/.
The corpora grow across runs (eval/out/fuzz/<target>/corpus); delete eval/out/fuzz to start over.

TARGET: run only these (names as in the table, e.g. graphml osm_pbf); default all.
Environment: SAM_SYNTH (a sam-synth binary for seeds; default build/tools/sam-synth/sam-synth,
skipped when absent), FUZZ_JOBS (targets run at once, default 2),
SAM_BUILD_LOCK (lock file held while building, default /tmp/sam-build.lock).
Exit: 0 when no target found anything, 1 otherwise, 2 on usage errors.
Goal (issue 16): >= 10 million executions in total, 0 crashes, 0 leaks, 0 timeouts. The
default is sized from the rates measured on a busy 2-core machine (eval/README.md, Fuzzing):
about 2,200 executions a second over two jobs, so 10 x 1000 s / 2 = 83 minutes for 10 million.
EOF
}
set -euo pipefail
case "${1:-}" in -h|--help) usage; exit 0 ;; esac
seconds=${1:-1000}
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then usage >&2; exit 2; fi
shift || true

root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build-fuzz
work=$root/eval/out/fuzz
shared=$(cd "$root/.." && pwd)/shared
osmnx=/usr/share/doc/python-osmnx-doc/examples/tests/input_data
all_targets=(graphml reference_json model_card gln frame_stream osm osm_pbf manifest train_manifest destinations
             osm_destinations)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  [[ " ${all_targets[*]} " == *" $t "* ]] || { echo "fuzz.sh: error: unknown target '$t'" >&2; exit 2; }
done

# ------------------------------------------------------------------ build
# Under a lock file that other builds on the machine can take too (SAM_BUILD_LOCK): a build
# racing an edit or another build can leave objects that ninja later takes for current.
lock=${SAM_BUILD_LOCK:-/tmp/sam-build.lock}
(
  flock 9
  if [ ! -f "$build/build.ninja" ]; then
    CC=clang CXX=clang++ nice cmake -S "$root" -B "$build" -G Ninja -DSAM_WITH_TORCH=OFF -DSAM_BUILD_TESTS=OFF \
      -DSAM_FUZZ=ON >&2
  fi
  nice ninja -C "$build" fuzz >&2
) 9>"$lock"

# ------------------------------------------------------------------ seeds
seeds=$work/seeds
rm -rf "$seeds"
mkdir -p "$seeds"
for t in "${all_targets[@]}"; do mkdir -p "$seeds/$t" "$work/$t/corpus" "$work/$t/artifacts"; done
cp_seeds() {  # cp_seeds TARGET FILE... (missing files are skipped)
  local t=$1; shift
  for f in "$@"; do [ -f "$f" ] && cp "$f" "$seeds/$t/$(basename "$f")"; done
  return 0
}
prefix_seed() {  # prefix_seed TARGET BYTE FILE [MAXBYTES]: the option byte, then the file
  local t=$1 byte=$2 f=$3 max=${4:-}
  [ -f "$f" ] || return 0
  { printf "$byte"; if [ -n "$max" ]; then head -c "$max" "$f"; else cat "$f"; fi; } >"$seeds/$t/$(basename "$f")"
}
shopt -s nullglob
synth=${SAM_SYNTH:-$root/build/tools/sam-synth/sam-synth}
gen=$work/generated
rm -rf "$gen"
mkdir -p "$gen"
if [ -x "$synth" ]; then
  for type in floorplan sketch satellite; do
    extra=(); [ "$type" = satellite ] && extra=(--georef)
    nice "$synth" --type "$type" --seed 1 --count 2 "${extra[@]}" -o "$gen/$type" -q >/dev/null ||
      echo "fuzz.sh: sam-synth --type $type failed: fewer seeds" >&2
  done
else
  echo "fuzz.sh: $synth not found: no sam-synth seeds" >&2
fi
[ -f "$osmnx/West-Oakland.osm.bz2" ] && bzcat "$osmnx/West-Oakland.osm.bz2" >"$gen/West-Oakland.osm"

cp_seeds graphml "$root"/fuzz/seeds/graphml/* "$root"/annotations/*.graphml "$gen"/*/*.graphml "$osmnx/short.graphml"
cp_seeds reference_json "$root"/fuzz/seeds/reference_json/* "$shared"/data/reference/*/*_graph.json \
  "$root"/examples/*/*_graph.json
cp_seeds manifest "$root"/fuzz/seeds/manifest/* "$root"/annotations/manifest.csv "$root"/eval/*.csv "$gen"/*/manifest.csv
cp_seeds train_manifest "$root"/fuzz/seeds/train_manifest/* "$root"/annotations/manifest.csv "$gen"/*/manifest.csv
cp_seeds model_card "$root"/fuzz/seeds/model_card/*
cp_seeds destinations "$root"/fuzz/seeds/destinations/*
cp_seeds osm_destinations "$root"/fuzz/seeds/osm_destinations/*
# GraphML destinations: option byte 1, then a SAM.
for f in "$root"/annotations/*.graphml; do prefix_seed destinations '\001' "$f" 65536; done
# Model files: the option byte picks the expected type ('1' gln, '2' node, '3' edge); only
# the header, card and the start of the weights matter to the envelope.
for f in "$root"/models/*.gln; do prefix_seed model_card 1 "$f" 65536; done
for f in "$root"/models/*_node.pt; do prefix_seed model_card 2 "$f" 65536; done
for f in "$root"/models/*_edge.pt; do prefix_seed model_card 3 "$f" 65536; done
"$build/fuzz/fuzz_seeds" gln "$seeds/gln"
for f in "$root"/models/*.gln; do prefix_seed gln '\001' "$f"; done
"$build/fuzz/fuzz_seeds" frames "$seeds/frame_stream"
# OSM: option byte '7' (every option on), then the file; PBF seeds re-encoded from the XML.
for f in "$root"/fuzz/seeds/osm/*.osm "$osmnx"/*.osm "$gen"/*.osm "$gen"/*/*.osm; do
  prefix_seed osm 7 "$f"
  "$build/fuzz/fuzz_seeds" pbf "$f" "$gen/$(basename "$f").pbf"
  prefix_seed osm_pbf 7 "$gen/$(basename "$f").pbf"
done

# ------------------------------------------------------------------ run
declare -A max_len=([graphml]=65536 [reference_json]=65536 [model_card]=16384 [gln]=65536 [frame_stream]=16384
                    [osm]=65536 [osm_pbf]=65536 [manifest]=4096 [train_manifest]=4096
                    [destinations]=65536 [osm_destinations]=4096)
declare -A dict=([graphml]=xml [osm]=xml [reference_json]=json [model_card]=json [gln]=json [frame_stream]=json
                 [train_manifest]=json [destinations]=xml)
run_one() {
  local t=$1 log=$work/$1/last.log
  local args=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -detect_leaks=1 -max_len="${max_len[$t]}"
              -print_final_stats=1 -artifact_prefix="$work/$t/artifacts/")
  [ -n "${dict[$t]:-}" ] && args+=(-dict="$root/fuzz/${dict[$t]}.dict")
  # TMPDIR: the scratch files of the file-reading targets stay in the work folder.
  mkdir -p "$work/$t/tmp" "$work/$t/previous"
  # The table counts this run's findings; earlier ones are kept in previous/.
  for f in "$work/$t/artifacts"/*; do mv "$f" "$work/$t/previous/"; done
  (cd "$work/$t" && TMPDIR="$work/$t/tmp" UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$root/fuzz/ubsan.supp" nice "$build/fuzz/${t}_fuzz" "${args[@]}" corpus "$seeds/$t" >"$log" 2>&1) || true
}
jobs_max=${FUZZ_JOBS:-2}
for t in "${targets[@]}"; do
  echo "fuzz.sh: $t for ${seconds} s ($(ls "$seeds/$t" | wc -l) seeds)" >&2
  run_one "$t" &
  while [ "$(jobs -rp | wc -l)" -ge "$jobs_max" ]; do wait -n || true; done
done
wait

# ------------------------------------------------------------------ table
count() { ls "$work/$1/artifacts" | grep -c "^$2-" || true; }
total=0
found=0
printf '%-16s %12s %8s %6s %8s %5s %7s %9s\n' target executions crashes leaks timeouts ooms corpus "exec/s"
for t in "${targets[@]}"; do
  log=$work/$t/last.log
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  execs=${execs:-0}
  c=$(count "$t" crash); l=$(count "$t" leak); to=$(count "$t" timeout); o=$(count "$t" oom)
  # A run that stopped on a finding before its final stats still counts as a finding.
  if [ -z "$rate" ] && [ $((c + l + to + o)) -eq 0 ]; then c="?"; found=1; fi
  printf '%-16s %12s %8s %6s %8s %5s %7s %9s\n' "$t" "$execs" "$c" "$l" "$to" "$o" "$(ls "$work/$t/corpus" | wc -l)" \
    "${rate:-?}"
  total=$((total + execs))
  [ "$c" = "?" ] || [ $((c + l + to + o)) -eq 0 ] || found=1
done
printf '%-16s %12s\n' total "$total"
if [ "$found" -ne 0 ]; then
  echo "fuzz.sh: findings: see eval/out/fuzz/<target>/artifacts and last.log" >&2
  exit 1
fi
