#include "sam/synth/dataset.hpp"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include <unistd.h>

#include <Eigen/Dense>

#include "sam/cli/runner.hpp"
#include "sam/error.hpp"
#include "sam/graph/validate.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"
#include "sam/synth/geojson.hpp"
#include "sam/synth/georef.hpp"

namespace sam::synth {

std::string map_stem(MapType type, std::uint64_t seed) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s_%06llu", to_string(type), static_cast<unsigned long long>(seed));
    return buf;
}

namespace {

// The layout simplification of a rendering as JSON members for the provenance; empty when
// there was none, so that maps laid out at the first try keep their bytes.
std::string layout_retry_json(const LayoutRetry& r) {
    if (r.rounds == 0) return {};
    std::string out = ",\"layout_retry\":{\"rounds\":" + std::to_string(r.rounds) + ",\"closed_rooms\":" + std::to_string(r.closed_rooms);
    if (r.min_gap_px >= 0) out += ",\"min_gap_px\":" + io::format_double(r.min_gap_px);
    if (r.added_px > 0) out += ",\"added_px\":" + std::to_string(r.added_px);
    return out + "}";
}

std::string describe(const LayoutRetry& r) {
    std::string out = "layout simplified in " + std::to_string(r.rounds) + " round(s)";
    if (r.closed_rooms > 0) out += ", " + std::to_string(r.closed_rooms) + " room(s) drawn without their door";
    if (r.min_gap_px >= 0) out += ", node gap relaxed to " + io::format_double(r.min_gap_px) + " px";
    if (r.added_px > 0) out += ", image grown by " + std::to_string(r.added_px) + " px";
    return out;
}

}  // namespace

GeneratedMap generate_map(MapType type, std::uint64_t seed, const RenderOptions& options, const std::string& image_name) {
    GeneratedMap m;
    m.type = type;
    m.seed = seed;
    m.world = type == MapType::satellite ? generate_outdoor(seed) : generate_indoor(seed);
    m.rendering = render(type, m.world, seed, options);
    auto& p = m.rendering.gt.sam.props();
    p.image = image_name.empty() ? map_stem(type, seed) + ".png" : image_name;
    p.crs = local_crs_wkt();
    const Transform& T = m.rendering.transform;
    if (!T.warped()) p.geotransform = world_geotransform(T);
    if (type == MapType::satellite) {
        const GeoReference g = georeference_for(m.world);
        p.extra["utm_epsg"] = std::to_string(g.epsg);
        p.extra["utm_origin"] = io::format_double(g.easting0) + " " + io::format_double(g.northing0);
    }
    p.provenance.tool = "sam-synth";
    p.provenance.version = sam::cli::version();
    p.provenance.parameters = std::string("{\"type\":\"") + to_string(type) + "\",\"seed\":" + std::to_string(seed) +
                              ",\"long_side\":" + std::to_string(options.long_side) + ",\"world\":\"" + m.world.style + "\"" +
                              (options.floorplan_styles.empty() || type != MapType::floorplan
                                   ? std::string()
                                   : ",\"style\":\"" + m.rendering.style + "\"") +
                              layout_retry_json(m.rendering.retry) + "}";
    return m;
}

std::string manifest_csv(const std::vector<DatasetEntry>& entries) {
    std::ostringstream out;
    out << "image,graphml,geometry,mask,seed,type,width,height,nodes,edges,geotiff,osm\n";
    for (const auto& e : entries)
        out << e.image << ',' << e.graphml << ',' << e.geometry << ',' << e.mask << ',' << e.seed << ',' << to_string(e.type) << ','
            << e.width << ',' << e.height << ',' << e.nodes << ',' << e.edges << ',' << e.geotiff << ',' << e.osm << '\n';
    return out.str();
}

std::vector<DatasetEntry> write_dataset(const DatasetOptions& o, const std::function<void(int)>& progress) {
    namespace fs = std::filesystem;
    if (o.count < 1) throw UsageError("--count must be at least 1");
    if (o.out_dir.empty()) throw UsageError("an output directory is required");
    if (o.render.long_side < 200 || o.render.long_side > 8000) throw UsageError("--size must lie in [200, 8000] px");
    if (o.georef && o.type != MapType::satellite) throw UsageError("--georef applies to satellite maps only");
    if (o.render.layout_only) throw UsageError("a dataset needs the images: layout_only is for checks");
    std::error_code ec;
    fs::create_directories(o.out_dir, ec);
    if (ec || !fs::is_directory(o.out_dir))
        throw IoError(o.out_dir + ": cannot create output directory" + (ec ? ": " + ec.message() : std::string()));
    if (::access(o.out_dir.c_str(), W_OK | X_OK) != 0) throw IoError(o.out_dir + ": cannot write: the folder is not writable");
    const fs::path dir(o.out_dir);
    // manifest.csv is written last and marks a complete dataset, which only --overwrite
    // replaces (refused up front rather than after writing half a dataset). A folder without
    // it holds an unfinished run (interrupted or failed): the rerun replaces the map files it
    // writes, which are the same bytes for the same options. Replacing a complete dataset
    // removes its manifest first, so that an interrupted --overwrite run leaves a folder
    // marked unfinished, not an old manifest over a mix of old and new maps.
    const fs::path manifest = dir / "manifest.csv";
    if (fs::exists(manifest, ec)) {
        if (!o.overwrite) throw OutputExistsError(manifest.string(), "the folder holds a complete dataset");
        fs::remove(manifest, ec);
        if (ec) throw IoError(manifest.string() + ": cannot remove the old manifest: " + ec.message());
    }
    std::vector<DatasetEntry> entries;
    for (int i = 0; i < o.count; ++i) {
        const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(i);
        const std::string stem = map_stem(o.type, seed);
        const std::string which = std::string(to_string(o.type)) + " seed " + std::to_string(seed);
        DatasetEntry e;
        e.image = stem + ".png";
        e.graphml = stem + ".graphml";
        e.geometry = stem + ".geojson";
        if (o.masks) e.mask = stem + "_mask.png";
        e.seed = seed;
        e.type = o.type;
        GeneratedMap m;
        try {
            m = generate_map(o.type, seed, o.render, e.image);
        } catch (const std::exception& x) {
            throw Error((dir / e.graphml).string() + ": cannot generate " + which + " at --size " +
                        std::to_string(o.render.long_side) + " (generator bug): " + x.what());
        }
        if (m.rendering.retry.rounds > 0) sam::cli::log(1, stem + ": " + describe(m.rendering.retry));
        const auto& sam = m.rendering.gt.sam;
        const auto report = validate(sam);
        if (!report.valid())
            throw Error((dir / e.graphml).string() + ": generated SAM of " + which + " does not validate (generator bug):\n" +
                        report.to_text());
        // Files of an unfinished run in this folder are replaced (see above).
        io::write_image(m.rendering.image, (dir / e.image).string(), true);
        io::write_graphml(sam, (dir / e.graphml).string(), true);
        for (const WorldLayer l : world_layers)
            io::write_all(world_layer_path((dir / e.geometry).string(), l), world_to_geojson(m.world, l, &m.rendering.gt),
                          true);
        if (o.masks) io::write_image(m.rendering.free_mask, (dir / e.mask).string(), true);
        if (o.georef) {
            e.geotiff = stem + ".tif";
            e.osm = stem + ".osm";
            const GeoReference g = georeference_for(m.world);
            write_geotiff(m.rendering.image, m.rendering.transform, m.world, g, (dir / e.geotiff).string(), true);
            io::write_all((dir / e.osm).string(), world_to_osm_xml(m.world, g), true);
        }
        e.width = m.rendering.image.cols;
        e.height = m.rendering.image.rows;
        e.nodes = sam.num_nodes();
        e.edges = sam.num_edges();
        entries.push_back(e);
        if (progress) progress(i);
    }
    io::write_all(manifest.string(), manifest_csv(entries), o.overwrite);
    return entries;
}

}  // namespace sam::synth
