file(GLOB SAM_NAV_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(NOT SAM_NAV_TESTS)
  return()  # the stage is being built up
endif()
sam_add_test(NAME nav_test SOURCES ${SAM_NAV_TESTS} LIBS sam_nav sam_io)
