add_library(sam_nn mobilenet.cpp mlp.cpp supcon.cpp model_file.cpp runtime.cpp)
target_include_directories(sam_nn PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_nn PUBLIC sam_io ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json ${OpenCV_LIBS} ${CMAKE_DL_LIBS})
# LibTorch's headers are not -Wextra clean; treat them as system headers.
target_include_directories(sam_nn SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
# Parsing torch/torch.h dominates the build on this 2-core machine: precompile it once.
target_precompile_headers(sam_nn PRIVATE <torch/torch.h> <nlohmann/json.hpp>)
