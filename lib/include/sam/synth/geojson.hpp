// A world's true geometry as GeoJSON in its local metric frame (docs/synth.md, "Geometry").
#pragma once

#include <string>

#include "sam/synth/ground_truth.hpp"
#include "sam/synth/world.hpp"

namespace sam::synth {

// The layers of a world's geometry, one geometry type each, since GDAL's GeoJSON driver (and
// so QGIS) reads a file as one layer of one type: points (junctions, trees, the SAM's nodes),
// lines (corridor / road centre-lines), polygons (free space, rooms, doors, buildings, water;
// all MultiPolygons).
enum class WorldLayer { points, lines, polygons };
inline constexpr WorldLayer world_layers[] = {WorldLayer::points, WorldLayer::lines, WorldLayer::polygons};
const char* to_string(WorldLayer layer);

// The file of one layer for a geometry name (io::geojson_layer_path, as export-geo's layers):
// "d/sketch_000001.geojson" -> "d/sketch_000001.points.geojson".
std::string world_layer_path(const std::string& path, WorldLayer layer);

// One layer as GeoJSON text (a FeatureCollection; coordinates in metres, x east, y north,
// marked with the local CRS local_crs_wkt()). When placed is given, the points layer gets the
// SAM's nodes as "sam_node" points (world positions) with the GraphML node ids.
// Deterministic: same world => byte-identical text.
std::string world_to_geojson(const World& world, WorldLayer layer, const PlacedGroundTruth* placed = nullptr);

// The local engineering CRS of every synthetic world, as WKT (a plain metric x/y frame).
const char* local_crs_wkt();

}  // namespace sam::synth
