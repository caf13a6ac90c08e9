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
if(SAM_WITH_TORCH AND TARGET sam_train AND TARGET sam_nav)
  # GLN step time: torch-free nav::Gln beside the LibTorch forward, one thread.
  add_executable(sam-gln-bench bench_gln.cpp)
  target_link_libraries(sam-gln-bench PRIVATE sam_train sam_nav)
endif()

if(TARGET sam_sim)
  add_executable(sam-sim-bench bench_sim.cpp)
  target_link_libraries(sam-sim-bench PRIVATE sam_sim sam_synth)
endif()
