add_executable(sam-train-export main.cpp)
target_link_libraries(sam-train-export PRIVATE sam_cli sam_train jemalloc)
target_precompile_headers(sam-train-export PRIVATE <torch/torch.h>)
install(TARGETS sam-train-export)
