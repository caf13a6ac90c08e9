# Needs LibTorch: skipped in a build with -DSAM_WITH_TORCH=OFF.
if(NOT SAM_WITH_TORCH)
  return()
endif()
add_executable(sam-read main.cpp edge_stage.cpp)
target_link_libraries(sam-read PRIVATE sam_tool_examples sam_cli sam_nodes sam_edges sam_roads sam_io sam_draw jemalloc)
target_precompile_headers(sam-read PRIVATE <torch/torch.h>)
install(TARGETS sam-read)
