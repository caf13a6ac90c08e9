// A world's true geometry as GeoJSON in its local metric frame (docs/synth.md, "Geometry").
#pragma once

#include <string>

#include "sam/synth/ground_truth.hpp"
#include "sam/synth/world.hpp"

namespace sam::synth {

// The GeoJSON text (a FeatureCollection; coordinates in metres, x east, y north). When
// placed is given, the SAM's nodes are added as "sam_node" points (world positions) with
// the GraphML node ids. Deterministic: same world => byte-identical text.
std::string world_to_geojson(const World& world, const PlacedGroundTruth* placed = nullptr);

// The local engineering CRS of every synthetic world, as WKT (a plain metric x/y frame).
const char* local_crs_wkt();

}  // namespace sam::synth
