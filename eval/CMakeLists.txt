# Benchmarks: built with the project, never run by the tests (timings vary by machine).
add_executable(bench_hungarian bench_hungarian.cpp)
target_link_libraries(bench_hungarian PRIVATE sam_eval)
