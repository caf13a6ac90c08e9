add_library(sam_train dataset.cpp sampler.cpp augment.cpp node_trainer.cpp gln_trainer.cpp)
target_include_directories(sam_train PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_train PUBLIC sam_nodes sam_nn sam_io sam_nav)
target_precompile_headers(sam_train PRIVATE <torch/torch.h> <nlohmann/json.hpp>)
