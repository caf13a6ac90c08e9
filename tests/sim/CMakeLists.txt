file(GLOB SAM_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(NOT SAM_SIM_TESTS)
  return()  # the stage is being built up
endif()
sam_add_test(NAME sim_test SOURCES ${SAM_SIM_TESTS} LIBS sam_sim sam_nav sam_synth)
