# Reads every map of MAPS into OUT/<stem>.graphml with one sam-read per map: make's own
# parallelism (-j) and restart (a finished SAM is up to date; sam-read writes atomically, so an
# interrupted map leaves nothing that looks finished). docs/batch.md.
#   make -k -j2 MAPS='scans/*.png' TYPE=floorplan OUT=out
# -k: a map that fails (its message names the file) does not stop the others; make exits 2.
# Each process pays the models' start-up (about 1 s); `sam-read --out-dir` reads a whole list
# in one process, 3.4 times as fast on 2 cores (parallel.sh is that way).
SAM_READ ?= sam-read
TYPE ?= floorplan
MAPS ?= scans/*.png
OUT ?= out
# One LibTorch thread per process: with make -j N, N processes share the cores.
READ_FLAGS ?= -q --threads 1

maps := $(wildcard $(MAPS))
vpath %.png $(sort $(dir $(maps)))
vpath %.jpg $(sort $(dir $(maps)))
vpath %.jpeg $(sort $(dir $(maps)))
sams := $(addprefix $(OUT)/,$(addsuffix .graphml,$(basename $(notdir $(maps)))))

all: $(sams)

$(OUT)/%.graphml: %.png | $(OUT)
	$(SAM_READ) $(READ_FLAGS) --type $(TYPE) $< -o $@
$(OUT)/%.graphml: %.jpg | $(OUT)
	$(SAM_READ) $(READ_FLAGS) --type $(TYPE) $< -o $@
$(OUT)/%.graphml: %.jpeg | $(OUT)
	$(SAM_READ) $(READ_FLAGS) --type $(TYPE) $< -o $@

$(OUT):
	mkdir -p $@

.PHONY: all
