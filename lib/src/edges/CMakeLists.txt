# Map-aware post-processing (free space, turn sides): no LibTorch, so its tests build fast.
add_library(sam_refine refine.cpp)
target_include_directories(sam_refine PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_refine PUBLIC sam_graph ${OpenCV_LIBS})

add_library(sam_edges sinkhorn.cpp neighbours.cpp assemble.cpp)
target_include_directories(sam_edges PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_edges PUBLIC sam_graph sam_refine sam_io ${TORCH_LIBRARIES} ${OpenCV_LIBS})
target_include_directories(sam_edges SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
# Parsing torch/torch.h dominates the build on this 2-core machine: precompile it once.
target_precompile_headers(sam_edges PRIVATE <torch/torch.h> <nlohmann/json.hpp>)
# phi_edge and its training need the shared network pieces (encoder, MLP heads, SupCon, model
# files) and, for validation metrics, lib/eval. Training lives in the same library: a second
# target would mean a second precompiled LibTorch header, minutes on this machine.
if(TARGET sam_nn)
  target_sources(sam_edges PRIVATE phi_edge.cpp train.cpp)
  target_link_libraries(sam_edges PUBLIC sam_nn sam_eval)
endif()
