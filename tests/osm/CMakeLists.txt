sam_add_test(NAME osm_test SOURCES osm_test.cpp LIBS sam_osm Osmium::Osmium nlohmann_json::nlohmann_json)
# The tests run the tool.
add_dependencies(osm_test sam-annotate)
