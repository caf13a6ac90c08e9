add_library(sam_nodes node_model.cpp predict.cpp)
target_include_directories(sam_nodes PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_nodes PUBLIC sam_nn sam_graph sam_io)
target_precompile_headers(sam_nodes PRIVATE <torch/torch.h> <nlohmann/json.hpp>)
