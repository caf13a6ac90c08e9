add_library(sam_eval hungarian.cpp match.cpp evaluate.cpp report.cpp)
target_include_directories(sam_eval PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_eval PUBLIC sam_graph PRIVATE nlohmann_json::nlohmann_json)
