// Georeferenced outputs of satellite worlds: a GeoTIFF of the rendering and an OSM XML file
// of the roads, in a real CRS (WGS 84 / UTM zone 48N, EPSG:32648, the reference crops' zone).
#pragma once

#include <array>
#include <string>

#include <opencv2/core.hpp>

#include "sam/synth/transform.hpp"
#include "sam/synth/world.hpp"

namespace sam::synth {

// Where a world's local frame sits in UTM: world (x, y) -> (easting0 + x, northing0 + y).
struct GeoReference {
    int epsg = 32648;
    double easting0 = 0;
    double northing0 = 0;
};

// A deterministic placement inside Singapore's part of UTM 48N, varying with the seed.
GeoReference georeference_for(const World& world);

// The GDAL geotransform (pixel corner -> world metres) of an un-warped rendering transform.
// Node pixels follow the project's convention (docs/osm.md): (x, y) is a pixel centre and
// the geotransform maps pixel corners, so GT(x + 0.5, y + 0.5) is the world point that T maps
// to (x, y), the point a node's geo_x/geo_y hold. Throws Error when transform is warped.
std::array<double, 6> world_geotransform(const Transform& transform);

// Writes image (8-bit BGR) as an RGB GeoTIFF whose geotransform and CRS follow the north-up
// rendering transform T and ref. Encoded in memory, written atomically with io::write_all;
// an existing file is an IoError unless overwrite.
void write_geotiff(const cv::Mat& image, const Transform& transform, const World& world, const GeoReference& ref,
                   const std::string& path, bool overwrite);

// OSM XML (version 0.6) of the world's roads: one node per centre-line vertex (junctions
// shared), one way per road with highway=* (primary for arterials, service for spurs to
// dead ends, residential/tertiary otherwise), width and lanes tags, lat/lon in WGS 84. Roads
// that leave the map continue 60 m beyond it, as real OSM data does. Deterministic.
std::string world_to_osm_xml(const World& world, const GeoReference& ref);

}  // namespace sam::synth
