sam_add_test(NAME train_test SOURCES sampler_test.cpp end_to_end_test.cpp cli_test.cpp LIBS sam_train jemalloc)
target_precompile_headers(train_test PRIVATE <torch/torch.h>)
add_dependencies(train_test sam-train-export sam-synth)
