# The robot-side runtime: planner, SAM crops, GLN inference from exported weights (no LibTorch),
# the SAM localisation system and the stdin/stdout protocol.
file(GLOB SAM_NAV_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT SAM_NAV_SOURCES)
  return()  # the stage is being built up
endif()
add_library(sam_nav ${SAM_NAV_SOURCES})
target_include_directories(sam_nav PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_nav PUBLIC sam_graph sam_io nlohmann_json::nlohmann_json)
