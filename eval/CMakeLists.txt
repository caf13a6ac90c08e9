# Benchmarks: built with the project, never run by the tests (timings vary by machine).
add_executable(bench_hungarian bench_hungarian.cpp)
target_link_libraries(bench_hungarian PRIVATE sam_eval)

if(SAM_WITH_TORCH AND TARGET sam_train)
  add_executable(sam-node-bench node_bench.cpp)
  target_link_libraries(sam-node-bench PRIVATE sam_cli sam_train jemalloc)
  target_precompile_headers(sam-node-bench PRIVATE <torch/torch.h>)
endif()
