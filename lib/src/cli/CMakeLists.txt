add_library(sam_cli runner.cpp)
target_include_directories(sam_cli PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_cli PUBLIC CLI11::CLI11 PRIVATE sam_io)
