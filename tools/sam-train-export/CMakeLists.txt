# Needs LibTorch: skipped in a build with -DSAM_WITH_TORCH=OFF.
if(NOT SAM_WITH_TORCH)
  return()
endif()
add_executable(sam-train-export main.cpp edge_command.cpp gln_command.cpp road_command.cpp provenance.cpp)
target_link_libraries(sam-train-export PRIVATE sam_tool_examples sam_cli sam_train sam_edges sam_roads sam_sim jemalloc)
target_precompile_headers(sam-train-export PRIVATE <torch/torch.h>)
install(TARGETS sam-train-export)
