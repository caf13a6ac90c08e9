add_executable(sam-annotate main.cpp commands.cpp cmd_import.cpp cmd_export.cpp cmd_validate.cpp cmd_osm.cpp cmd_from_mask.cpp cmd_draw.cpp
               cmd_edit.cpp map_page.cpp)
target_link_libraries(sam-annotate PRIVATE sam_tool_examples sam_cli sam_io sam_osm sam_eval sam_draw sam_edit nlohmann_json::nlohmann_json)
install(TARGETS sam-annotate)
