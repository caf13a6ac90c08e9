add_library(sam_draw scene.cpp draw.cpp)
target_include_directories(sam_draw PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_draw PUBLIC sam_eval sam_io ${OpenCV_LIBS})
target_include_directories(sam_draw SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
