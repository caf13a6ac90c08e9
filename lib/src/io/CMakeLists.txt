add_library(sam_io file.cpp geojson.cpp graphml.cpp reference_json.cpp image.cpp xml.cpp model_card.cpp map_list.cpp destinations.cpp model_dir.cpp)
target_include_directories(sam_io PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_io PUBLIC sam_graph ${OpenCV_LIBS} nlohmann_json::nlohmann_json PRIVATE EXPAT::EXPAT)
target_include_directories(sam_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# Where the bundled models are (sam/io/model_dir.hpp): beside the running binary as installed
# (bin/../share/sam/models, whatever the prefix), and the source tree's models/ for binaries that
# run inside this build tree.
include(GNUInstallDirs)
file(RELATIVE_PATH SAM_RELATIVE_MODEL_DIR ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/sam/models)
set_source_files_properties(model_dir.cpp PROPERTIES COMPILE_DEFINITIONS
  "SAM_SOURCE_MODEL_DIR=\"${PROJECT_SOURCE_DIR}/models\";SAM_BUILD_DIR=\"${PROJECT_BINARY_DIR}\";SAM_RELATIVE_MODEL_DIR=\"${SAM_RELATIVE_MODEL_DIR}\"")
