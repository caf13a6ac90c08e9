add_library(sam_io file.cpp graphml.cpp reference_json.cpp image.cpp xml.cpp model_card.cpp map_list.cpp destinations.cpp)
target_include_directories(sam_io PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_io PUBLIC sam_graph ${OpenCV_LIBS} nlohmann_json::nlohmann_json PRIVATE EXPAT::EXPAT)
target_include_directories(sam_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
