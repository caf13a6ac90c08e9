// sam-annotate osm: OpenStreetMap roads + georeferenced image -> ground-truth SAM (docs/osm.md).
// sam-annotate export-geo: any georeferenced SAM -> GeoJSON (EPSG:4326) or osmnx GraphML.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "sam/cli/runner.hpp"
#include "sam/error.hpp"
#include "sam/graph/validate.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/osm/osm.hpp"

namespace sam::annotate {
namespace {

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::string cur;
    std::istringstream in(s);
    while (std::getline(in, cur, sep)) out.push_back(cur);
    return out;
}

void write_text(const std::string& text, const OutputOptions& out) {
    io::write_all(out.output, text, out.overwrite);
}

// GeoJSON output, one layer per file: GDAL's GeoJSON driver reads a file as one layer of one
// geometry type, so a file mixing Points and LineStrings shows as "Geometry: Unknown" in QGIS.
struct GeoJsonOutput {
    std::string layer = "both";
    void add(CLI::App& app) {
        app.add_option("--layer", layer,
                       "GeoJSON layer: nodes (Points) or edges (LineStrings) to OUT, or both to OUT.nodes.geojson and "
                       "OUT.edges.geojson (OUT less its .geojson)")
            ->check(CLI::IsMember({"both", "nodes", "edges"}))
            ->capture_default_str();
    }
    std::vector<osm::GeoLayer> layers() const {
        if (layer == "nodes") return {osm::GeoLayer::nodes};
        if (layer == "edges") return {osm::GeoLayer::edges};
        return {osm::GeoLayer::nodes, osm::GeoLayer::edges};
    }
    std::string path(const OutputOptions& out, osm::GeoLayer l) const {
        return layer == "both" ? osm::geojson_layer_path(out.output, l) : out.output;
    }
    // Before any work, as OutputOptions::check.
    void check(const OutputOptions& out) const {
        if (layer == "both" && out.output == "-")
            throw UsageError("GeoJSON has one layer per file: give -o OUT (writes OUT.nodes.geojson and "
                             "OUT.edges.geojson) or --layer nodes|edges to write one layer to stdout");
        for (auto l : layers()) cli::require_new_output(path(out, l), out.overwrite);
    }
    // Every layer is made before the first is written, so an error leaves no file.
    void write(const Sam& sam, const OutputOptions& out) const {
        std::vector<std::pair<std::string, std::string>> files;
        for (auto l : layers()) files.emplace_back(path(out, l), osm::to_geojson(sam, l));
        for (const auto& [p, text] : files) {
            io::write_all(p, text, out.overwrite);
            if (p != "-") cli::log(1, "wrote " + p);
        }
    }
};

class OsmCommand : public Command {
public:
    const char* name() const override { return "osm"; }
    const char* description() const override {
        return "Ground-truth SAM from OpenStreetMap roads (XML, .osm.bz2, PBF) and a georeferenced image";
    }
    void setup(CLI::App& app) override {
        app.add_option("osm", m_osm, "OSM file (.osm, .osm.bz2, .osm.gz, .osm.pbf; '-' = stdin with --osm-format)")
            ->required();
        app.add_option("--osm-format", m_osm_format,
                       "OSM format when the name does not tell (osm, osm.bz2, osm.gz, pbf)")
            ->check(CLI::IsMember({"osm", "xml", "osm.bz2", "osm.gz", "pbf", "osm.pbf", "opl"}));
        app.add_option("image", m_image,
                       "Georeferenced image (GeoTIFF, or any GDAL raster with a geotransform and CRS)")
            ->required();
        app.add_option("--world-file", m_geo.world_file, "World file giving the image's geotransform");
        app.add_option("--crs", m_geo.crs, "CRS of the image when it has none (EPSG:n, WKT or PROJ)");
        app.add_option("--highway", m_highway,
                       "Comma-separated highway classes to use, or 'all' (default: roads for vehicles and robots, "
                       "see docs/osm.md)");
        app.add_option("--oneway", m_oneway, "One-way roads: 'respect' (edges one way) or 'ignore' (both ways)")
            ->check(CLI::IsMember({"respect", "ignore"}))
            ->capture_default_str();
        app.add_option("--tolerance", m_net.tolerance_m, "Junction consolidation radius in metres (as osmnx)")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
        app.add_option("--arm-offset", m_build.arm_offset_m,
                       "Distance of the arm changepoints from a junction centre, metres")
            ->check(CLI::PositiveNumber)
            ->capture_default_str();
        app.add_option("--arm-offset-px", m_arm_px,
                       "Arm offset in image pixels instead (converted with the image's ground resolution)")
            ->check(CLI::PositiveNumber)
            ->excludes("--arm-offset");
        app.add_option("--arm-fraction", m_build.arm_fraction, "Arm offset at most this fraction of the arm's road")
            ->check(CLI::Range(0.05, 0.5))
            ->capture_default_str();
        app.add_option("--turn-threshold", m_build.turn_threshold_deg,
                       "Turns sharper than this (degrees) are turn-left/right")
            ->check(CLI::Range(1.0, 89.0))
            ->capture_default_str();
        app.add_option("--bend-angle", m_net.bend_angle_deg,
                       "Road bends at least this sharp (degrees) get changepoints; 0 = none")
            ->check(CLI::Range(0.0, 180.0))
            ->capture_default_str();
        app.add_option("--bend-window", m_bend_window,
                       "Chord length on each side of a bend vertex, metres (default: arm offset)")
            ->check(CLI::PositiveNumber);
        app.add_option(
               "--max-deviation", m_net.max_deviation_m,
               "Split roads straying farther than this (metres) from their straight edge by waypoints; 0 = never")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
        app.add_option("--destination", m_dest_args, "Destination LON,LAT[,NAME] (repeatable)");
        app.add_option("--destinations", m_dest_file, "File of destinations, one LON,LAT[,NAME] a line ('#' comments)");
        app.add_flag("--named-destinations", m_named,
                     "Add named OSM features (amenities, buildings, ...) as destinations");
        app.add_option("--snap", m_snap, "Destinations farther than this from a road (metres) are skipped")
            ->check(CLI::PositiveNumber)
            ->capture_default_str();
        app.add_option("--format", m_format, "Output: SAM GraphML, osmnx-flavoured GraphML, or GeoJSON (EPSG:4326)")
            ->check(CLI::IsMember({"graphml", "osmnx", "geojson"}))
            ->capture_default_str();
        app.add_option("--junctions", m_junctions, "Also write the consolidated OSM junctions as CSV to this file");
        m_out.add(app, "Output");
        m_geojson.add(app);
    }

    int run() override {
        if (m_format == "geojson")
            m_geojson.check(m_out);
        else
            m_out.check();
        if (!m_junctions.empty()) cli::require_new_output(m_junctions, m_out.overwrite);
        const osm::GeoReference ref = osm::read_georeference(m_image, m_geo);
        const osm::GeoFrame frame(ref);
        cli::log(1, m_image + ": " + std::to_string(ref.width) + " x " + std::to_string(ref.height) + " px, " +
                        std::to_string(frame.metres_per_pixel()) + " m/px, CRS " +
                        (ref.crs.size() > 40 ? "(WKT)" : ref.crs));

        if (m_arm_px > 0) m_build.arm_offset_m = m_arm_px * frame.metres_per_pixel();
        osm::OsmReadOptions ro;
        if (!m_highway.empty()) ro.highways = split(m_highway, ',');
        ro.respect_oneway = m_oneway == "respect";
        ro.named_features = m_named;
        ro.format = m_osm_format;
        const osm::OsmData data = osm::read_osm(m_osm, ro);
        cli::log(1, m_osm + ": " + std::to_string(data.ways.size()) + " roads, " +
                        std::to_string(data.locations.size()) + " node locations");
        if (data.missing_node_refs > 0)
            cli::log(0, m_osm + ": " + std::to_string(data.missing_node_refs) +
                            " road node references have no location in the file (roads broken there)");

        m_net.bend_window_m = m_bend_window > 0 ? m_bend_window : m_build.arm_offset_m;
        m_net.bend_min_end_m = m_build.arm_offset_m;
        osm::RoadNetwork net = osm::build_road_network(data, frame, m_net);
        const std::size_t junctions = net.junction_count();

        std::vector<osm::DestinationSpec> dests;
        for (const auto& d : m_dest_args) dests.push_back(osm::parse_destination(d, "--destination"));
        if (!m_dest_file.empty()) {
            const auto from_file = osm::parse_destinations(io::read_all(m_dest_file), m_dest_file);
            dests.insert(dests.end(), from_file.begin(), from_file.end());
        }
        for (const auto& f : data.features) dests.push_back({f.lon, f.lat, f.name.empty() ? f.ref : f.name});
        const std::size_t added = osm::add_destinations(net, frame, dests, m_snap, m_build.arm_offset_m);
        if (added < dests.size())
            cli::log(0, std::to_string(dests.size() - added) + " of " + std::to_string(dests.size()) +
                            " destinations lie outside the image or farther than " + io::format_double(m_snap) +
                            " m from a road");
        if (!m_junctions.empty()) write_junctions(net, frame);

        osm::SamBuildStats st;
        Sam sam = osm::build_sam(net, frame, m_build, &st);
        sam.props().image = std::filesystem::path(m_image).filename().string();
        sam.props().provenance.tool = "sam-annotate osm";
        sam.props().provenance.version = cli::version();
        nlohmann::ordered_json params = {{"osm", std::filesystem::path(m_osm).filename().string()},
                                         {"highway", m_highway.empty() ? "default" : m_highway},
                                         {"oneway", m_oneway},
                                         {"tolerance_m", m_net.tolerance_m},
                                         {"arm_offset_m", m_build.arm_offset_m},
                                         {"arm_fraction", m_build.arm_fraction},
                                         {"turn_threshold_deg", m_build.turn_threshold_deg},
                                         {"bend_angle_deg", m_net.bend_angle_deg},
                                         {"bend_window_m", m_net.bend_window_m},
                                         {"max_deviation_m", m_net.max_deviation_m}};
        sam.props().provenance.parameters = params.dump();

        ValidationOptions vo;
        vo.missing_reverse_is_error = st.oneway_roads == 0;  // one-way roads have no reverse edges
        const auto report = validate(sam, vo);
        if (!report.valid()) throw Error("the generated SAM is invalid (a bug):\n" + report.to_text());

        if (m_format == "graphml")
            io::write_graphml(sam, m_out.output, m_out.overwrite);
        else if (m_format == "osmnx")
            write_text(osm::to_osmnx_graphml(sam), m_out);
        else
            m_geojson.write(sam, m_out);
        cli::log(0, std::to_string(sam.num_nodes()) + " nodes, " + std::to_string(sam.num_edges()) + " edges from " +
                        std::to_string(junctions) + " junctions, " + std::to_string(st.bends) + " bends, " +
                        std::to_string(st.waypoints) + " waypoints, " + std::to_string(st.dead_ends) + " dead ends, " +
                        std::to_string(st.boundary) + " boundary nodes, " + std::to_string(added) + " destinations; " +
                        std::to_string(st.oneway_roads) + " one-way roads" +
                        (st.dropped_exits ? ", " + std::to_string(st.dropped_exits) +
                                                " exits dropped (more than 3 per heading, or their reverse was)"
                                          : ""));
        return cli::exit_ok;
    }

private:
    void write_junctions(const osm::RoadNetwork& net, const osm::GeoFrame& frame) const {
        std::vector<int> arms(net.nodes.size(), 0);
        for (const auto& r : net.roads) {
            ++arms[static_cast<std::size_t>(r.from)];
            ++arms[static_cast<std::size_t>(r.to)];
        }
        std::ostringstream o;
        o.precision(12);
        o << "key,arms,geo_x,geo_y,px,py,lon,lat,osm_nodes\n";
        for (std::size_t k = 0; k < net.nodes.size(); ++k) {
            const auto& n = net.nodes[k];
            if (n.kind != osm::RoadNodeKind::junction || n.osm_nodes.empty()) continue;
            double x = 0, y = 0, lon = 0, lat = 0;
            frame.pixel_to_crs(n.pos.px, n.pos.py, x, y);
            frame.crs_to_lonlat(x, y, lon, lat);
            o << k << ',' << arms[k] << ',' << x << ',' << y << ',' << n.pos.px << ',' << n.pos.py << ',' << lon << ','
              << lat << ',';
            for (std::size_t i = 0; i < n.osm_nodes.size(); ++i) o << (i ? " " : "") << n.osm_nodes[i];
            o << '\n';
        }
        io::write_all(m_junctions, o.str(), m_out.overwrite);
    }

    std::string m_osm, m_osm_format, m_image, m_highway, m_oneway = "respect", m_dest_file, m_format = "graphml",
                                                         m_junctions;
    std::vector<std::string> m_dest_args;
    bool m_named = false;
    double m_snap = 50.0, m_bend_window = 0.0, m_arm_px = 0.0;
    osm::GeoReferenceOptions m_geo;
    osm::NetworkOptions m_net;
    osm::SamBuildOptions m_build;
    OutputOptions m_out;
    GeoJsonOutput m_geojson;
};

class ExportGeoCommand : public Command {
public:
    const char* name() const override { return "export-geo"; }
    const char* description() const override {
        return "Export a georeferenced SAM as GeoJSON (EPSG:4326) or osmnx-flavoured GraphML";
    }
    void setup(CLI::App& app) override {
        app.add_option("sam", m_input, "Georeferenced SAM GraphML ('-' = stdin)")->required();
        app.add_option("--format", m_format, "geojson (EPSG:4326, lon/lat) or osmnx (GraphML for osmnx.load_graphml)")
            ->check(CLI::IsMember({"geojson", "osmnx"}))
            ->capture_default_str();
        m_out.add(app, "Output");
        m_geojson.add(app);
    }
    int run() override {
        if (m_format == "geojson")
            m_geojson.check(m_out);
        else
            m_out.check();
        const Sam sam = io::read_graphml(m_input);
        try {
            if (m_format == "geojson")
                m_geojson.write(sam, m_out);
            else
                write_text(osm::to_osmnx_graphml(sam), m_out);
        } catch (const IoError&) {
            throw;
        } catch (const Error& e) {
            throw Error(io::display_name(m_input) + ": " + e.what());
        }
        return cli::exit_ok;
    }

private:
    std::string m_input, m_format = "geojson";
    OutputOptions m_out;
    GeoJsonOutput m_geojson;
};

}  // namespace

std::unique_ptr<Command> make_osm_command() {
    return std::make_unique<OsmCommand>();
}
std::unique_ptr<Command> make_export_geo_command() {
    return std::make_unique<ExportGeoCommand>();
}

}  // namespace sam::annotate
