# The shared runner (issue 13): exit codes, common options after a subcommand, --threads, output checks.
sam_add_test(NAME cli_runner_test SOURCES runner_test.cpp LIBS sam_cli sam_io)
sam_add_test(NAME cli_consistency_test SOURCES cli_consistency_test.cpp LIBS sam_io)
add_dependencies(cli_consistency_test sam-annotate sam-eval sam-nav sam-synth)
sam_add_test(NAME sam_annotate_cli_test SOURCES sam_annotate_test.cpp LIBS sam_io)
add_dependencies(sam_annotate_cli_test sam-annotate)
sam_add_test(NAME sam_nav_cli_test SOURCES sam_nav_test.cpp LIBS sam_nav sam_io)
add_dependencies(sam_nav_cli_test sam-nav)
# sam-model info / recard (issue 13): LibTorch-free, so also in a -DSAM_WITH_TORCH=OFF build.
sam_add_test(NAME sam_model_cli_test SOURCES sam_model_test.cpp LIBS sam_io nlohmann_json::nlohmann_json)
add_dependencies(sam_model_cli_test sam-model)
# Same input, same bytes (issue 16): sam-synth and sam-nav sim here, sam-read below.
sam_add_test(NAME determinism_cli_test SOURCES determinism_test.cpp LIBS sam_io)
add_dependencies(determinism_cli_test sam-synth sam-nav)
if(SAM_WITH_TORCH)
  sam_add_test(NAME sam_read_determinism_test SOURCES sam_read_determinism_test.cpp LIBS sam_io nlohmann_json::nlohmann_json)
  add_dependencies(sam_read_determinism_test sam-read sam-synth)
  # The scale test of issue 15 section 1: generated floor-plans at 0.25x-4x, read with --px-per-metre.
  sam_add_test(NAME sam_read_scale_test SOURCES sam_read_scale_test.cpp LIBS sam_eval sam_io)
  add_dependencies(sam_read_scale_test sam-read sam-synth)
  # The inputs archives hold (issue 12 part 2): GeoTIFF georeferencing kept, PDF pages (--page, --dpi, a batch's _pN).
  sam_add_test(NAME sam_read_pages_test SOURCES sam_read_pages_test.cpp LIBS sam_io GDAL::GDAL)
  add_dependencies(sam_read_pages_test sam-read sam-synth sam-annotate)
  # The batch recipes of docs/batch.md (Makefile, GNU parallel); skipped without GNU parallel.
  add_test(NAME batch_recipes
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/batch_recipes_test.sh ${CMAKE_BINARY_DIR}/tools ${CMAKE_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR}/scratch/batch_recipes)
  set_tests_properties(batch_recipes PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

# The bad-input matrix (issue 16): every tool and input against missing, empty, truncated, corrupt,
# huge and hostile files; one ctest case per tool or subcommand (bad_input_matrix.py --list shows
# the cases). /usr/bin/python3 for PIL (python3-pil), which makes the JPEG and TIFF inputs.
set(SAM_BAD_INPUT_GROUPS sam-annotate.import sam-annotate.export sam-annotate.validate sam-annotate.draw
    sam-annotate.edit sam-annotate.osm sam-annotate.from-mask sam-annotate.export-geo sam-eval sam-synth sam-nav sam-model)
if(SAM_WITH_TORCH)
  list(PREPEND SAM_BAD_INPUT_GROUPS sam-read sam-train-export)
endif()
# Under a sanitizer no address-space cap: ASan and TSan reserve terabytes of shadow at start.
set(SAM_BAD_INPUT_CAP)
if(SAM_SANITIZE)
  set(SAM_BAD_INPUT_CAP --memory-cap-mb 0)
endif()
foreach(group IN LISTS SAM_BAD_INPUT_GROUPS)
  add_test(NAME bad_input.${group}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_matrix.py --tools ${CMAKE_BINARY_DIR}/tools
                   --source ${CMAKE_SOURCE_DIR} --group ${group} ${SAM_BAD_INPUT_CAP})
  set_tests_properties(bad_input.${group} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS bad_input)
endforeach()
