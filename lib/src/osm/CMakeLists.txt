# sam_osm: OpenStreetMap roads + georeferenced images -> SAM (libosmium, GDAL/OGR; no LibTorch).
find_package(Osmium REQUIRED)
find_package(GDAL CONFIG REQUIRED)
# Imported targets are directory-scoped; the tools and tests linking the static sam_osm
# need them too.
set_target_properties(Osmium::Osmium GDAL::GDAL PROPERTIES IMPORTED_GLOBAL TRUE)

add_library(sam_osm geo.cpp reader.cpp network.cpp build.cpp export.cpp from_mask.cpp destinations.cpp raster.cpp)
target_include_directories(sam_osm PUBLIC ${SAM_INCLUDE_DIR})
target_link_libraries(sam_osm PUBLIC sam_graph sam_io PRIVATE GDAL::GDAL Osmium::Osmium nlohmann_json::nlohmann_json)
