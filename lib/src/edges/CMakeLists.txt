add_library(sam_edges sinkhorn.cpp neighbours.cpp assemble.cpp)
target_include_directories(sam_edges PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_edges PUBLIC sam_graph sam_io ${TORCH_LIBRARIES} ${OpenCV_LIBS})
target_include_directories(sam_edges SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
target_precompile_headers(sam_edges PRIVATE <torch/torch.h>)
# phi_edge itself needs the shared network pieces (encoder, MLP heads, model files).
if(TARGET sam_nn)
  target_link_libraries(sam_edges PUBLIC sam_nn)
  target_sources(sam_edges PRIVATE phi_edge.cpp)
  # Training is a separate target: sam-read links the inference part only.
  add_library(sam_edges_train train.cpp)
  target_link_libraries(sam_edges_train PUBLIC sam_edges sam_eval)
  target_precompile_headers(sam_edges_train REUSE_FROM sam_edges)
endif()
