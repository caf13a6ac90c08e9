sam_add_test(NAME osm_test SOURCES osm_test.cpp LIBS sam_osm Osmium::Osmium nlohmann_json::nlohmann_json)
# The tests run the tool.
add_dependencies(osm_test sam-annotate)

sam_add_test(NAME from_mask_test SOURCES from_mask_test.cpp LIBS sam_osm sam_synth sam_eval)
add_dependencies(from_mask_test sam-annotate)

# GeoJSON for GIS tools, read back through GDAL/OGR (issue 13); runs sam-synth and sam-annotate.
sam_add_test(NAME geojson_test SOURCES geojson_test.cpp
             LIBS sam_osm sam_synth sam_io GDAL::GDAL nlohmann_json::nlohmann_json)
add_dependencies(geojson_test sam-annotate sam-synth)
