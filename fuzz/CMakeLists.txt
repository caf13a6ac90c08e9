# libFuzzer targets, one per parser of outside input (issue 16). Built with SAM_FUZZ=ON
# (instrument.cmake); run by eval/fuzz.sh, which also makes the seed corpora.
function(sam_add_fuzz name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name}_fuzz ${name}_fuzz.cpp ${F_SOURCES})
  target_include_directories(${name}_fuzz PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name}_fuzz PRIVATE ${F_LIBS})
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  list(APPEND SAM_FUZZ_TARGETS ${name}_fuzz)
  set(SAM_FUZZ_TARGETS ${SAM_FUZZ_TARGETS} PARENT_SCOPE)
endfunction()

# Drops the functions nothing calls, so that a target may compile a source file whose other
# functions need what the fuzz build lacks. start-stop-gc: else the coverage tables, found
# through __start_/__stop_ symbols, keep every function alive.
function(gc_unused target)
  target_compile_options(${target} PRIVATE -ffunction-sections -fdata-sections)
  target_link_options(${target} PRIVATE -Wl,--gc-sections -Wl,-z,start-stop-gc)
endfunction()

sam_add_fuzz(graphml LIBS sam_io sam_graph)
sam_add_fuzz(reference_json LIBS sam_io sam_graph)
sam_add_fuzz(model_card LIBS sam_io)
sam_add_fuzz(gln LIBS sam_nav sam_io)
sam_add_fuzz(frame_stream LIBS sam_nav)
sam_add_fuzz(osm LIBS sam_osm)
sam_add_fuzz(osm_pbf LIBS sam_osm)
# parse_manifest's source alone, not sam_eval: clang 14 cannot compile evaluate.cpp (a lambda
# capturing a structured binding, C++20 P1091, came in clang 16).
# The report functions that need evaluate.cpp are dropped at link time (gc_unused below).
sam_add_fuzz(manifest SOURCES ${SAM_SOURCE_DIR}/lib/src/eval/report.cpp LIBS sam_graph nlohmann_json::nlohmann_json)
gc_unused(manifest_fuzz)
# The training manifest parser lives in the LibTorch stage's folder but needs no LibTorch
# itself; its one source file is compiled here (instrumented like the libraries).
sam_add_fuzz(train_manifest SOURCES ${SAM_SOURCE_DIR}/lib/src/train/dataset.cpp LIBS sam_io sam_graph)
# sam-read's --destinations parser (io::parse_destinations). sam-annotate osm's (parse_destination)
# is in an unnamed namespace of the tool (tools/sam-annotate/cmd_osm.cpp) and has no target.
sam_add_fuzz(destinations LIBS sam_io sam_graph)

# Seed maker for eval/fuzz.sh: PBF from OSM XML, small GLN files, binary frames. Not a fuzzer.
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE sam_nav sam_io Osmium::Osmium)

add_custom_target(fuzz DEPENDS ${SAM_FUZZ_TARGETS} fuzz_seeds)
