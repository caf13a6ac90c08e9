// Satellite ground truth from OpenStreetMap (SYSTEM.md section 6, docs/osm.md): reads OSM
// roads (libosmium: XML, .osm.bz2, PBF), projects them into a georeferenced image, builds a
// clipped, consolidated road network and turns it into a SAM in the reference pattern
// (arm changepoints around each junction and sharp bend, go-forward edges along roads).
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "sam/graph/sam.hpp"
#include "sam/osm/geo.hpp"

namespace sam::osm {

// ---------------------------------------------------------------- OSM input

struct OsmWay {
    std::int64_t id = 0;
    std::string highway;
    std::string name;
    int oneway = 0;  // 0 both ways, +1 in node order only, -1 against node order only
    std::vector<std::int64_t> nodes;
};

// A named OSM object usable as a destination (named node, or the centroid of a named way
// that is not a road).
struct OsmFeature {
    std::string ref;  // "node/123", "way/45"
    std::string name;
    double lon = 0.0;
    double lat = 0.0;
};

struct OsmData {
    std::unordered_map<std::int64_t, std::pair<double, double>> locations;  // node id -> lon, lat
    std::vector<OsmWay> ways;                                               // the selected roads, in file order
    std::vector<OsmFeature> features;                                       // named features (only when asked for)
    std::size_t missing_node_refs = 0;  // way node references without a location in the file
};

struct OsmReadOptions {
    // Highway classes to keep ("all" = every highway=* way). Empty = default_highway_classes().
    std::vector<std::string> highways;
    bool respect_oneway = true;   // false: every road both ways
    bool named_features = false;  // collect OsmData::features
    // libosmium format ("osm", "osm.bz2", "pbf", ...); empty = from the file name ("-" = stdin
    // needs one).
    std::string format;
};

// Roads for vehicles and wheeled robots: motorway..residential (+ _link), living_street,
// service, unclassified, road. Not footway/path/cycleway/steps/track/construction.
std::vector<std::string> default_highway_classes();

// Reads an OSM file (format from the name: .osm, .osm.bz2, .osm.gz, .pbf, .osm.pbf, or
// options.format; "-" = stdin).
// Throws IoError when it cannot be opened and FormatError naming the file for truncated or
// malformed data.
OsmData read_osm(const std::string& path, const OsmReadOptions& options = {});

// ---------------------------------------------------------------- Road network

struct GeoPoint {
    double mx = 0.0, my = 0.0;  // local metric frame (GeoFrame), metres
    double px = 0.0, py = 0.0;  // image pixels
};

// waypoint: a single changepoint splitting a long curved road (go-forward both ways).
enum class RoadNodeKind { junction, bend, dead_end, boundary, destination, waypoint };
// "junction", "bend", "dead-end", "boundary", "destination", "waypoint".
const char* to_string(RoadNodeKind kind);

struct RoadNode {
    RoadNodeKind kind = RoadNodeKind::junction;
    GeoPoint pos;
    std::vector<std::int64_t> osm_nodes;  // OSM nodes merged into it (junctions)
    std::string name;                     // destinations
    // Junctions and bends: the arm offset of this cluster, metres (> 0 overrides
    // SamBuildOptions::arm_offset_m; networks read from a mask scale it with the road width).
    double arm_offset_m = 0.0;
};

struct Road {
    int from = -1, to = -1;      // RoadNode indices
    std::vector<GeoPoint> line;  // from -> to; line.front()/back() are the nodes' positions
    bool forward = true;         // travel from -> to allowed
    bool backward = true;        // travel to -> from allowed
    std::int64_t osmid = 0;      // first OSM way
    std::string highway, name;
    // Length along line, metres.
    double length_m() const;
};

struct RoadNetwork {
    std::vector<RoadNode> nodes;
    std::vector<Road> roads;
    // Number of nodes of kind junction.
    std::size_t junction_count() const;
};

struct NetworkOptions {
    // Junction consolidation radius in metres, as osmnx consolidate_intersections: every
    // junction is buffered by it and overlapping buffers merge (so junctions closer than
    // 2 x tolerance, joined by a road, become one). 0 = no consolidation.
    double tolerance_m = 10.0;
    // Bends: a road vertex where the direction turns by at least bend_angle_deg, measured
    // between chords of bend_window_m on each side, becomes a bend node (0 = no bends).
    double bend_angle_deg = 60.0;
    double bend_window_m = 30.0;
    // Bends closer than this to a road's end are left to the junction there.
    double bend_min_end_m = 30.0;
    // A road whose geometry strays farther than this (metres) from the straight line between
    // its ends is split at its farthest vertex by a waypoint, recursively (Douglas-Peucker),
    // so that straight SAM edges follow curved roads. 0 = never.
    double max_deviation_m = 15.0;
};

// Projects the roads into the image, clips them at the image bounds (a road leaving the
// image ends at a boundary node), removes degree-2 shape points, consolidates junctions and
// splits roads at sharp bends. Throws Error when no road lies inside the image.
RoadNetwork build_road_network(const OsmData& data, const GeoFrame& frame, const NetworkOptions& options = {});

// The last steps of build_road_network, for networks made otherwise (from a road mask):
// splices roads through junction nodes with exactly two road ends, drops nodes no road
// touches (renumbering), then splits roads at sharp bends and long curves (options' bend and
// max_deviation fields; their metres are the GeoPoints' mx/my units).
void simplify_road_network(RoadNetwork& net, const NetworkOptions& options);

struct DestinationSpec {
    double lon = 0.0, lat = 0.0;
    std::string name;
};

// One "LON,LAT[,NAME]" destination (sam-annotate osm --destination; the name may hold commas).
// Both coordinates finite, |lat| <= 90, |lon| <= 180; else throws UsageError naming `where`.
DestinationSpec parse_destination(const std::string& text, const std::string& where);

// A --destinations file's text: one "LON,LAT[,NAME]" a line, blank lines and '#' comments
// skipped. Throws FormatError naming NAME:LINE and the fault.
std::vector<DestinationSpec> parse_destinations(const std::string& text, const std::string& name);

// Joins each destination to the nearest road (within max_snap_m metres) by a spur road from
// a new T junction on the road; returns how many were added (the rest are outside the image
// or too far from a road). A destination on the road itself gets a spur of spur_m to the side.
std::size_t add_destinations(RoadNetwork& net, const GeoFrame& frame, const std::vector<DestinationSpec>& dests,
                             double max_snap_m = 50.0, double spur_m = 30.0);

// ---------------------------------------------------------------- SAM

struct SamBuildOptions {
    // Arm changepoints sit this far along each arm from the junction (or bend) centre,
    // clamped to arm_fraction of the arm's road length.
    double arm_offset_m = 30.0;
    double arm_fraction = 0.4;
    // Turns sharper than this (degrees, left or right) are turn-left / turn-right.
    double turn_threshold_deg = 45.0;
    // Exits turning by this much or more (U-turns, e.g. onto the other carriageway of a
    // dual carriageway) get no edge.
    double uturn_deg = 160.0;
};

struct SamBuildStats {
    std::size_t junctions = 0, bends = 0, dead_ends = 0, boundary = 0, destinations = 0, waypoints = 0;
    std::size_t dropped_exits = 0;       // exits beyond the 3 behaviours of a heading
    std::size_t resolved_conflicts = 0;  // headings where two exits fell in one behaviour
    std::size_t oneway_roads = 0;
    std::size_t uturns = 0;  // exits skipped as U-turns
};

// The SAM of a road network in the image's pixel coordinates, with node geo_x/geo_y in the
// image CRS and the graph's crs, geotransform, image size and map_type "satellite" set.
Sam build_sam(const RoadNetwork& net, const GeoFrame& frame, const SamBuildOptions& options = {},
              SamBuildStats* stats = nullptr);

// The same for a network without georeference (GeoPoint mx/my = px/py): map_type
// "satellite", no CRS, geotransform, image size or node geo_x/geo_y (the caller sets the size).
Sam build_sam(const RoadNetwork& net, const SamBuildOptions& options = {}, SamBuildStats* stats = nullptr);

// ---------------------------------------------------------------- Export

// The GeoJSON layers of a SAM. GDAL's GeoJSON driver (and so QGIS) reads a file as one
// layer of one geometry type, so nodes and edges go to separate FeatureCollections.
enum class GeoLayer { nodes, edges };
const char* to_string(GeoLayer layer);

// GeoJSON FeatureCollection in EPSG:4326 (RFC 7946, lon/lat order) of one layer:
// nodes = a Point per node (id, kind, x/y pixels, score), edges = a LineString per edge (id,
// source, target, behaviour, slot, score, scale); extra attributes added typed (numbers as
// numbers, true/false as booleans). Throws Error when the SAM is not georeferenced
// (georeference_of).
std::string to_geojson(const Sam& sam, GeoLayer layer);

// The file of one layer for an output name: "a/x.geojson" or "a/x" -> "a/x.nodes.geojson".
std::string geojson_layer_path(const std::string& path, GeoLayer layer);

// GraphML in the flavour osmnx.load_graphml reads: integer node ids, graph crs, node x/y in
// CRS units plus osmid and street_count, edges with key (element id), osmid, length (metres)
// and oneway; all values typed string as osmnx writes them; SAM fields kept as sam_*.
std::string to_osmnx_graphml(const Sam& sam);

}  // namespace sam::osm
