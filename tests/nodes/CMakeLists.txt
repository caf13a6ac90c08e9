sam_add_test(NAME nodes_test SOURCES cluster_test.cpp scoring_test.cpp cli_test.cpp LIBS sam_nodes)
target_precompile_headers(nodes_test PRIVATE <torch/torch.h>)
add_dependencies(nodes_test sam-read)
