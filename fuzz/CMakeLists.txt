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

sam_add_fuzz(graphml LIBS sam_io sam_graph)
sam_add_fuzz(reference_json LIBS sam_io sam_graph)
sam_add_fuzz(model_card LIBS sam_io)
sam_add_fuzz(gln LIBS sam_nav sam_io)
sam_add_fuzz(frame_stream LIBS sam_nav)
sam_add_fuzz(osm LIBS sam_osm)
sam_add_fuzz(osm_pbf LIBS sam_osm)
sam_add_fuzz(manifest LIBS sam_eval)
# The training manifest parser lives in the LibTorch stage's folder but needs no LibTorch
# itself; its one source file is compiled here (instrumented like the libraries).
sam_add_fuzz(train_manifest SOURCES ${SAM_SOURCE_DIR}/lib/src/train/dataset.cpp LIBS sam_io sam_graph)
# sam-read's --destinations parser (io::parse_destinations) and sam-annotate osm's
# (osm::parse_destinations, LON,LAT[,NAME] lines).
sam_add_fuzz(destinations LIBS sam_io sam_graph)
sam_add_fuzz(osm_destinations LIBS sam_osm)

# Seed maker for eval/fuzz.sh: PBF from OSM XML, small GLN files, binary frames. Not a fuzzer.
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE sam_nav sam_io Osmium::Osmium)

add_custom_target(fuzz DEPENDS ${SAM_FUZZ_TARGETS} fuzz_seeds)
