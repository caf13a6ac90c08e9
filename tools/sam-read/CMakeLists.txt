add_executable(sam-read main.cpp)
target_link_libraries(sam-read PRIVATE sam_cli sam_nodes sam_io jemalloc)
target_precompile_headers(sam-read PRIVATE <torch/torch.h>)
install(TARGETS sam-read)
