# sam-nav: the robot-side runtime (plan, run) and the navigation simulator (sim). No LibTorch:
# the GLN runs from exported weights, so the runtime starts in milliseconds.
file(GLOB SAM_NAV_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(sam-nav ${SAM_NAV_TOOL_SOURCES})
target_link_libraries(sam-nav PRIVATE sam_tool_examples sam_cli sam_nav sam_io)
if(TARGET sam_sim)
  target_link_libraries(sam-nav PRIVATE sam_sim)
  target_compile_definitions(sam-nav PRIVATE SAM_NAV_WITH_SIM=1)
endif()
install(TARGETS sam-nav)
