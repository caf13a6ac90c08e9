add_library(sam_roads road_model.cpp road_train.cpp)
target_include_directories(sam_roads PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_roads PUBLIC sam_nn sam_io sam_osm)
target_precompile_headers(sam_roads PRIVATE <torch/torch.h> <nlohmann/json.hpp>)
