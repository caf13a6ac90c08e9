// GeoJSON files as GIS tools read them (docs/tools.md, "GeoJSON"): GDAL's GeoJSON driver, and so
// QGIS, reads a file as one layer of one geometry type (a file mixing Points and LineStrings
// shows as "Geometry: Unknown"), so every GeoJSON output of the tools is one file per layer.
#pragma once

#include <string>
#include <string_view>

namespace sam::io {

// The file of one layer for an output name: "a/x.geojson" or "a/x" -> "a/x.LAYER.geojson"
// ("x.json" -> "x.json.LAYER.geojson"). Shared by sam-annotate export-geo (nodes, edges) and
// sam-synth's world geometry (points, lines, polygons).
std::string geojson_layer_path(const std::string& path, std::string_view layer);

}  // namespace sam::io
