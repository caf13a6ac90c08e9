find_package(GDAL REQUIRED)
sam_add_test(NAME synth_test SOURCES ground_truth_test.cpp render_test.cpp floorplan_styles_test.cpp dataset_test.cpp
             LIBS sam_synth sam_io nlohmann_json::nlohmann_json GDAL::GDAL)
# Every seed of the splits' first hundreds at every size (about a minute on one core).
sam_add_test(NAME synth_seeds_test SOURCES seeds_test.cpp LIBS sam_synth sam_io)
sam_add_test(NAME synth_cli_test SOURCES cli_test.cpp LIBS sam_synth sam_io)
add_dependencies(synth_cli_test sam-synth)
