find_package(Eigen3 REQUIRED NO_MODULE)
find_package(GDAL REQUIRED)
add_library(sam_synth world.cpp transform.cpp ground_truth.cpp raster.cpp draw_util.cpp render.cpp floorplan_styles.cpp satellite.cpp
            geojson.cpp georef.cpp dataset.cpp)
target_include_directories(sam_synth PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_synth PUBLIC sam_graph sam_io Eigen3::Eigen ${OpenCV_LIBS}
                      PRIVATE sam_cli nlohmann_json::nlohmann_json GDAL::GDAL)
target_include_directories(sam_synth SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
