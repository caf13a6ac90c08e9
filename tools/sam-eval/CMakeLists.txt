add_executable(sam-eval main.cpp)
target_link_libraries(sam-eval PRIVATE sam_tool_examples sam_eval sam_io sam_cli)
install(TARGETS sam-eval)
