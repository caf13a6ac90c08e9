# sam-model: prints and edits model cards without LibTorch (the card envelope is in sam_io), so it
# starts in milliseconds and works in a build with -DSAM_WITH_TORCH=OFF.
add_executable(sam-model main.cpp)
target_link_libraries(sam-model PRIVATE sam_tool_examples sam_cli sam_io nlohmann_json::nlohmann_json)
install(TARGETS sam-model)
