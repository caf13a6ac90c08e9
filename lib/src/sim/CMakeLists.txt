# The navigation simulator: world geometry, depth rendering, robot, behaviour controller,
# ground-truth supervisor, episodes.
file(GLOB SAM_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT SAM_SIM_SOURCES)
  return()  # the stage is being built up
endif()
add_library(sam_sim ${SAM_SIM_SOURCES})
target_include_directories(sam_sim PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_sim PUBLIC sam_nav sam_synth sam_graph sam_io ${OpenCV_LIBS}
                      PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(sam_sim SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
