// Datasets of synthetic maps: world + rendering + ground truth + geometry, by seed.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sam/synth/render.hpp"
#include "sam/synth/world.hpp"

namespace sam::synth {

// One map. The world depends only on (seed, indoor/outdoor), so floor-plan and sketch of the
// same seed show the same building; the rendering's randomness is seeded separately.
struct GeneratedMap {
    MapType type = MapType::sketch;
    std::uint64_t seed = 0;
    World world;
    Rendering rendering;
};

// Generates one map; the SAM carries image name, size, map type, CRS, (for un-warped
// renderings) the geotransform pixel -> world metres, and provenance.
GeneratedMap generate_map(MapType type, std::uint64_t seed, const RenderOptions& options = {},
                          const std::string& image_name = {});

struct DatasetOptions {
    MapType type = MapType::sketch;
    std::uint64_t seed = 0;   // first seed; maps use seed, seed+1, ... seed+count-1
    int count = 1;
    std::string out_dir;
    bool overwrite = false;   // replace existing files
    bool masks = false;       // also write the free-space mask PNG per map
    bool georef = false;      // satellite only: also a GeoTIFF and an OSM XML file per map
    RenderOptions render;
};

struct DatasetEntry {
    // File names relative to out_dir; geometry is the world geometry's name "<stem>.geojson",
    // written as its layers (world_layer_path: <stem>.points/.lines/.polygons.geojson).
    std::string image, graphml, geometry, mask;
    std::string geotiff, osm;                    // with georef
    std::uint64_t seed = 0;
    MapType type = MapType::sketch;
    int width = 0, height = 0;
    std::size_t nodes = 0, edges = 0;
};

// File stem of a map: "<type>_<seed, 6+ digits>".
std::string map_stem(MapType type, std::uint64_t seed);

// Writes every map (PNG, GraphML, GeoJSON layers [, mask PNG] [, GeoTIFF, OSM]) and, last,
// DIR/manifest.csv (columns: image,graphml,geometry,mask,seed,type,width,height,nodes,edges,
// geotiff,osm; optional files empty when not written). Creates out_dir. Each file is
// written atomically. The manifest marks a complete dataset: an existing one is an IoError
// unless overwrite (checked before any work), and overwrite removes it first. A folder
// without one holds an unfinished run, whose map files are replaced. A map that cannot be
// generated is an Error naming its type, seed and size. progress(i) is called after map i
// (may be empty).
std::vector<DatasetEntry> write_dataset(const DatasetOptions& options,
                                        const std::function<void(int)>& progress = {});

// The manifest text for entries.
std::string manifest_csv(const std::vector<DatasetEntry>& entries);

}  // namespace sam::synth
