# Benchmarks and evaluation programs: built with the project, never run by the tests
# (timings vary by machine).
add_executable(bench_hungarian bench_hungarian.cpp)
target_link_libraries(bench_hungarian PRIVATE sam_eval)

if(SAM_WITH_TORCH AND TARGET sam_train)
  add_executable(sam-node-bench node_bench.cpp)
  target_link_libraries(sam-node-bench PRIVATE sam_cli sam_train jemalloc)
  target_precompile_headers(sam-node-bench PRIVATE <torch/torch.h>)
endif()
if(SAM_WITH_TORCH AND TARGET sam_edges)
  add_executable(bench_edges bench_edges.cpp)
  target_link_libraries(bench_edges PRIVATE sam_edges CLI11::CLI11 jemalloc)
  target_precompile_headers(bench_edges PRIVATE <torch/torch.h>)
  add_executable(eval_edges eval_edges.cpp)
  target_link_libraries(eval_edges PRIVATE sam_edges CLI11::CLI11 jemalloc)
  target_precompile_headers(eval_edges REUSE_FROM bench_edges)
endif()
