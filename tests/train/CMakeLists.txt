sam_add_test(NAME train_test SOURCES sampler_test.cpp end_to_end_test.cpp cli_test.cpp LIBS sam_train jemalloc)
target_precompile_headers(train_test PRIVATE <torch/torch.h>)
add_dependencies(train_test sam-train-export sam-synth)
# The GLN trainer and its export (own target: it needs neither the tools nor the node stage's data).
sam_add_test(NAME train_gln_test SOURCES gln_test.cpp LIBS sam_train)
target_precompile_headers(train_gln_test PRIVATE <torch/torch.h>)
# Same seed, same weights, whatever --threads (issue 16).
sam_add_test(NAME train_determinism_test SOURCES determinism_test.cpp LIBS sam_train)
add_dependencies(train_determinism_test sam-train-export sam-synth)
