add_library(sam_graph sam.cpp validate.cpp geometry.cpp ops.cpp)
target_include_directories(sam_graph PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_graph PUBLIC Boost::graph)
