sam_add_test(NAME roads_test SOURCES road_test.cpp LIBS sam_roads sam_synth sam_eval)
target_precompile_headers(roads_test PRIVATE <torch/torch.h>)
add_dependencies(roads_test sam-read sam-train-export)
