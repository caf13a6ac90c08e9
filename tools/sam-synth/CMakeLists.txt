add_executable(sam-synth main.cpp)
target_link_libraries(sam-synth PRIVATE sam_tool_examples sam_synth sam_cli)
install(TARGETS sam-synth)
