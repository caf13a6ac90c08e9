# Evaluation targets; the benchmarks themselves are built by CMake (eval/CMakeLists.txt).
#   make -C eval table1 [BUILD=../build] [REF=../../shared/data/reference] [MODELS=../models]
#                       [OUT=out/table1] [THREADS=2]
#   make -C eval table2 [BUILD=../build] [MODELS=../models]   (OUT, EPISODES, ... as variables of table2.sh)
# Paths are relative to eval/. See eval/README.md.
BUILD ?= ../build
REF ?= $(or $(SAM_REFERENCE_DIR),../../shared/data/reference)
MODELS ?= ../models
OUT ?= out/table1
THREADS ?= 2

.PHONY: table1 table2 regression

table1:
	BUILD='$(BUILD)' REF='$(REF)' MODELS='$(MODELS)' OUT='$(OUT)' THREADS='$(THREADS)' ./table1.sh

# Table II in simulation (eval/table2.sh): OUT defaults to out/table2 there.
table2:
	BUILD='$(BUILD)' MODELS='$(MODELS)' ./table2.sh

regression:
	./regression.sh --build '$(BUILD)' --ref '$(REF)' --models '$(MODELS)'
