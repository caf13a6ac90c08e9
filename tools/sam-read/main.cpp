// sam-read: reads a map image into a Scene Action Map.
//   sam-read --model node.model --type sketch map.png > sam.graphml       (nodes, then edges)
//   sam-read --stage nodes --model node.model map.png > nodes.graphml
//   sam-read --nodes-from annotated.graphml --edge-model edge.model map.png (edges on given nodes)
//   sam-read --type sketch map.png -o sam.graphml --draw sam.png            (and an overlay picture)
// The stages run in order (nodes, then edges and post-processing); --stage names the last.
// Exit codes: 0 ok, 1 runtime/data error, 2 usage error.
#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "sam/cli/runner.hpp"
#include "sam/cli/tool_examples.hpp"
#include "sam/draw/draw.hpp"
#include "sam/error.hpp"
#include "sam/graph/ops.hpp"
#include "sam/graph/validate.hpp"
#include "sam/io/destinations.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"
#include "sam/io/map_list.hpp"
#include "sam/io/model_card.hpp"
#include "sam/nn/runtime.hpp"
#include "sam/roads/road_model.hpp"
#include "sam/nodes/predict.hpp"
#include "sam/osm/raster.hpp"
#include <opencv2/imgproc.hpp>

#include "edge_stage.hpp"

extern "C" {
const char* malloc_conf = "dirty_decay_ms:-1,muzzy_decay_ms:-1";
}

namespace {

struct ReadOptions {
    std::string input = "-";
    std::string output = "-";
    std::string stage = "edges";
    std::string type;  // map type: picks the bundled edge model
    std::string node_model;
    std::string destinations;
    std::string draw;    // overlay picture (.png or .svg), written after the GraphML
    std::string scores;  // node score heat map (.png)
    std::string road_model;     // phi_road: the whole read through a road mask (satellite)
    double road_threshold = -1;  // < 0 = the road model's
    std::string road_mask;      // also write the road mask read (.png)
    // The bundled road model was picked by the map type: a read it does not keep gives way to its
    // card's fallback model (RoadModelParams::fallback), and a sketch's in the end to the node and
    // edge networks: when its mask holds no road the destinations reach, or (sketches) when it is
    // more pieces than the model's card keeps (RoadModelParams::keep_pieces; eval/README.md).
    bool road_default = false;
    bool overwrite = false;
    bool per_patch = false;
    int threads = 1;  // cli::add_threads_option sets the default: the machine's cores
    double scale = 1.0;  // the map is resampled by this before it is read; outputs in its own pixels
    std::string px_per_metre;  // --px-per-metre P: the map's scale; scale = the model's native / P
    int page = 0;              // --page N of a PDF or multi-page TIFF (0: page 1; a batch reads every page)
    double dpi = sam::osm::default_pdf_dpi;  // --dpi: a PDF's rasterisation
    // Batch mode (several maps in one process, docs/tools.md "sam-read: many maps"):
    std::vector<std::string> inputs;  // the positional maps
    std::string out_dir;              // outputs DIR/<stem>.graphml
    std::string manifest;             // CSV of image[,destinations][,output][,type]
    std::string report;               // a line per map (.csv, else JSON lines)
    bool skip_existing = false;
    bool announce_type = true;  // log a map type taken from the node model's card (a batch says it once)
    sam::nodes::NodeOptions nodes;
    sam::read::EdgeStageOptions edges;
    // nodes.refine stays at 2, the shift-and-stitch passes per axis that sam-train-export tunes
    // the threshold and cluster radius with: another value moves the score field under them.
};

// --scale: a pixel position of the input map in the resampled map, and back.
using sam::io::from_scaled;
using sam::io::to_scaled;
template <class F>
void move_nodes(sam::Sam& sam, F&& f) {
    for (auto v : sam.nodes()) {
        const cv::Point2d p = f(cv::Point2d(sam.node(v).x, sam.node(v).y));
        sam.node(v).x = p.x;
        sam.node(v).y = p.y;
    }
}
std::string scale_text(double f) {
    std::ostringstream s;
    s << f;
    return s.str();
}

// --px-per-metre: the native scale (px/m) of the model that first looks at the map's pixels (the
// node model; the edge model with --nodes-from; the road model for a road read), from its card.
// Sets o.node_model / o.edges.model to the file used, so that the stages take the same one.
// Usage error when the card records none.
double native_px_per_metre(ReadOptions& o, sam::read::ModelCache& models, std::string& file) {
    using namespace sam;
    nlohmann::json card;
    if (!o.road_model.empty()) {
        file = o.road_model;
        card = models.road(file).card;
    } else if (!o.edges.nodes_from.empty()) {
        if (o.edges.model.empty() && o.type.empty())
            throw UsageError("--px-per-metre with --nodes-from takes the edge model's native scale: give --type or --edge-model");
        if (o.edges.model.empty()) o.edges.model = read::default_model(o.type, "edge");
        file = o.edges.model;
        card = models.edge(file).card;
    } else {
        if (o.node_model.empty()) o.node_model = read::default_model(o.type, "node");
        file = o.node_model;
        card = models.node(file).card;
    }
    std::optional<io::NativeScale> n;
    try {
        n = io::native_scale(card);
    } catch (const std::invalid_argument& e) {
        throw FormatError(io::display_name(file), 0, e.what());
    }
    if (!n)
        throw UsageError(io::display_name(file) + " records no native scale, so --px-per-metre cannot say how far to resample: "
                         "give --scale F, or record it in the card (sam-model recard MODEL --patch FILE, FILE holding "
                         "{\"native_scale\": {\"px_per_metre\": P}})");
    return n->px_per_metre;
}

// Stage 1: changepoints from phi_node, plus the user's destinations.
sam::Sam run_nodes_stage(const cv::Mat& image, const ReadOptions& o, const std::vector<cv::Point2d>& destinations,
                         nlohmann::json& params, std::string& scores_png, sam::read::ModelCache& models) {
    using namespace sam;
    const std::string model_path = o.node_model.empty() ? read::default_model(o.type, "node") : o.node_model;
    cli::log(1, "node model " + model_path);
    nodes::NodeModel& model = models.node(model_path);
    nodes::NodeOptions no = o.nodes;
    no.mode = o.per_patch ? nodes::ScoringMode::per_patch : nodes::ScoringMode::dense;
    GraphProps bounds;
    bounds.image_width = image.cols;
    bounds.image_height = image.rows;
    for (std::size_t i = 0; i < destinations.size(); ++i)
        if (!inside_image(bounds, destinations[i].x, destinations[i].y)) {
            const cv::Point2d p = from_scaled(destinations[i], o.scale);
            std::ostringstream at;
            at << "destination " << i + 1 << " at (" << p.x << ", " << p.y << ") is outside the map ("
               << std::lround(image.cols / o.scale) << " x " << std::lround(image.rows / o.scale) << " px)";
            throw FormatError(io::display_name(o.destinations), 0, at.str());
        }
    nodes::ScoreGrid grid;
    const auto cps = nodes::predict_changepoints(image, model, no, &grid);
    if (!o.scores.empty()) {
        const double threshold = no.threshold >= 0 ? no.threshold : model.params.threshold;
        scores_png = io::encode_image(nodes::score_heatmap(image, grid, threshold), o.scores);
    }
    cli::log(1, std::to_string(cps.size()) + " changepoints, " + std::to_string(destinations.size()) + " destinations");
    Sam sam = nodes::make_node_sam(cps, destinations, image.cols, image.rows, model.params.map_type);
    params["node_model"] = {{"file", std::filesystem::path(model_path).filename().string()},
                            {"map_type", model.params.map_type},
                            {"seed", model.card.contains("training") ? model.card["training"].value("seed", 0) : 0}};
    params["grid_step"] = no.grid_step > 0 ? no.grid_step : model.params.grid_step;
    params["threshold"] = no.threshold >= 0 ? no.threshold : model.params.threshold;
    params["cluster_radius"] = no.cluster_radius >= 0 ? no.cluster_radius : model.params.cluster_radius;
    params["scoring"] = o.per_patch ? "per-patch" : "dense";
    if (!o.per_patch) {
        params["refine"] = no.refine;
        params["views"] = no.views > 0 ? no.views : model.params.views;
    }
    sam.props().provenance.model = std::filesystem::path(model_path).filename().string();
    return sam;
}

// The whole read through phi_road: road probability -> mask -> the reference's SAM rules
// (sam::osm::sam_from_mask), spanning the user's destinations when given.
// warnings: where the destinations the read leaves out are told (nullptr: logged now; else kept
// for a read that the networks' read may yet replace).
sam::Sam run_road_read(const cv::Mat& image, const ReadOptions& o, const std::vector<cv::Point2d>& destinations,
                       nlohmann::json& params, std::string& mask_png, sam::read::ModelCache& models,
                       std::vector<std::string>* warnings = nullptr) {
    using namespace sam;
    roads::RoadModel* model = &models.road(o.road_model);
    cli::log(1, "road model " + o.road_model);
    roads::RoadReadOptions ro;
    ro.threshold = o.road_threshold;
    ro.destinations = destinations;
    roads::RoadReadResult r;
    try {
        r = roads::read_with_roads(image, *model, ro);
    } catch (const UsageError&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(io::display_name(o.input) + ": " + e.what());
    }
    if (!o.road_mask.empty()) mask_png = io::encode_image(r.mask, o.road_mask);
    cli::log(1, std::to_string(r.stats.junctions) + " junctions, road width " + std::to_string(r.stats.road_width_px) +
                    " px; destinations: " + std::to_string(r.stats.destinations_at_ends) + " at road ends, " +
                    std::to_string(r.stats.destinations_on_roads) + " on roads, " +
                    std::to_string(r.stats.destinations_by_spur) + " by a spur through the free space, " +
                    std::to_string(r.stats.destinations_unsnapped) + " too far from a road, " +
                    std::to_string(r.stats.destinations_isolated) + " alone on a piece of road");
    std::vector<std::string> told;
    if (r.stats.destinations_unsnapped > 0)
        told.push_back("warning: " + std::to_string(r.stats.destinations_unsnapped) +
                       " destinations lie far from every road read and are left out");
    if (r.stats.destinations_isolated > 0)
        told.push_back("warning: " + std::to_string(r.stats.destinations_isolated) +
                       " destinations lie alone on a piece of road that no free space joins to the rest and are left out");
    if (warnings)
        warnings->insert(warnings->end(), told.begin(), told.end());
    else
        for (const auto& w : told) cli::log(0, w);
    params["road_model"] = {{"file", std::filesystem::path(o.road_model).filename().string()},
                            {"seed", model->card.contains("training") ? model->card["training"].value("seed", 0) : 0}};
    params["road_threshold"] = o.road_threshold >= 0 ? o.road_threshold : model->params.threshold;
    params["road_width_px"] = r.stats.road_width_px;
    if (r.free_threshold >= 0) {
        params["free_threshold"] = r.free_threshold;
        if (r.grey_plateau >= 0)
            cli::log(1, "free space: brighter than " + std::to_string(r.free_threshold) + " (above the plateau of grey " +
                            std::to_string(r.grey_plateau) + ", unknown or filled, not free; the card says " +
                            std::to_string(model->params.free_threshold) + ")");
    }
    r.sam.props().provenance.model = std::filesystem::path(o.road_model).filename().string();
    return std::move(r.sam);
}

struct ReadCounts {
    std::size_t nodes = 0, edges = 0;
};

// One map: o.input into o.output (and o.draw, o.scores).
int read_map(const ReadOptions& given, sam::read::ModelCache& models, ReadCounts* counts = nullptr) {
    using namespace sam;
    ReadOptions o = given;
    if (o.stage != "nodes" && o.stage != "edges") throw UsageError("--stage must be nodes or edges");
    // Satellite maps, floor-plans and sketches: the whole read goes through the bundled road
    // model (road mask -> the reference's SAM rules; eval/README.md: end-to-end (C) F1 .76 on
    // TuasSouth3 against .23 through the node and edge networks, .85 on floorplan-synth against
    // .47, .87 on sketch-synth against .76), unless a node-stage option asks for the networks.
    // A read the model does not keep gives way to its card's fallback model (floor-plans: the
    // full-resolution model), and a sketch's in the end to the networks (road_default).
    if (o.road_model == "none") {
        o.road_model.clear();
    } else if (o.road_model.empty() && (o.type == "satellite" || o.type == "floorplan" || o.type == "sketch") &&
               o.stage == "edges" && o.edges.nodes_from.empty() && o.node_model.empty() && o.scores.empty() &&
               o.edges.model.empty()) {
        try {
            o.road_model = read::default_model(o.type, "road");
        } catch (const IoError& e) {
            throw IoError(std::string(e.what()) + " (or --road-model none: the node and edge networks)");
        }
        o.road_default = true;
    }
    // No silent default: the map type picks the bundled models and the post-processing, so it
    // comes from --type or from a file the user gave (the --model card, the --nodes-from graph).
    if (o.type.empty() && o.node_model.empty() && o.edges.nodes_from.empty() && o.road_model.empty())
        throw UsageError("give --type sketch, floorplan or satellite (it picks the bundled models), or a --model");
    if (o.input == "-" && o.destinations == "-") throw UsageError("the map and --destinations cannot both be stdin");
    if (o.input == "-" && o.edges.nodes_from == "-") throw UsageError("the map and --nodes-from cannot both be stdin");
    if (!o.edges.nodes_from.empty() && o.stage == "nodes") throw UsageError("--nodes-from replaces the nodes stage: use --stage edges");
    if ((o.draw == "-" || o.scores == "-") && o.output == "-")
        throw UsageError("the GraphML and a --draw/--scores picture cannot both go to stdout");
    if (o.draw == "-" && o.scores == "-") throw UsageError("--draw and --scores cannot both go to stdout");
    if (!o.road_model.empty()) {
        if (!o.edges.nodes_from.empty() || o.stage == "nodes" || !o.scores.empty() || !o.node_model.empty() ||
            !o.edges.model.empty())
            throw UsageError("--road-model reads the whole map through a road mask: not with --nodes-from, --stage nodes, "
                             "--scores, --model or --edge-model");
        if (o.road_mask == "-" && o.output == "-") throw UsageError("the GraphML and --road-mask cannot both go to stdout");
        if (!o.road_mask.empty() && o.road_mask != "-" && std::filesystem::path(o.road_mask).extension() != ".png")
            throw UsageError("--road-mask writes PNG: give a .png file name");
    } else if (!o.road_mask.empty()) {
        throw UsageError("--road-mask needs --road-model");
    }
    if (!o.scores.empty() && !o.edges.nodes_from.empty()) throw UsageError("--scores needs the nodes stage: not with --nodes-from");
    if (!o.scores.empty() && o.scores != "-" && std::filesystem::path(o.scores).extension() != ".png")
        throw UsageError("--scores writes PNG: give a .png file name");
    // Checked before the (slow) stages run: a bad extension must not cost a whole read.
    const draw::Format draw_format = o.draw.empty() ? draw::Format::png : draw::format_for(o.draw);
    if (!o.scores.empty() && (o.scale != 1.0 || !o.px_per_metre.empty()))
        throw UsageError("--scores draws the resampled map's score grid: not with --scale or --px-per-metre");
    auto same = [](const std::string& a, const std::string& b) {
        if (a.empty() || b.empty() || a == "-" || b == "-") return false;
        std::error_code ec;
        return a == b || std::filesystem::weakly_canonical(a, ec) == std::filesystem::weakly_canonical(b, ec);
    };
    if (same(o.output, o.draw) || same(o.output, o.scores) || same(o.draw, o.scores) || same(o.output, o.road_mask) ||
        same(o.draw, o.road_mask))
        throw UsageError("-o, --draw, --scores and --road-mask must name different files");
    // Every output is opened before the slow stages: a folder that does not exist or a file that
    // exists without --overwrite fails now, not after a whole read. Each is written to its
    // temporary file and renamed into place only when the whole read has succeeded, so that a
    // failure (or a signal) leaves none of them behind.
    io::OutputFile graphml_out(o.output, o.overwrite || o.output == "-");
    std::optional<io::OutputFile> draw_out, scores_out;
    if (!o.draw.empty()) draw_out.emplace(o.draw, o.overwrite || o.draw == "-");
    if (!o.scores.empty()) scores_out.emplace(o.scores, o.overwrite || o.scores == "-");
    std::optional<io::OutputFile> mask_out;
    if (!o.road_mask.empty()) mask_out.emplace(o.road_mask, o.overwrite || o.road_mask == "-");
    // --px-per-metre P: resampled by the model's native scale / P (from its card, checked before
    // the map is read).
    std::string native_file;
    double native_ppm = 0;
    if (!o.px_per_metre.empty()) native_ppm = native_px_per_metre(o, models, native_file);
    // A PDF page rasterised at --dpi, a TIFF's page, a GeoTIFF's georeferencing (sam/osm/raster.hpp).
    const osm::MapPage map_page = osm::read_map_page(o.input, {std::max(o.page, 1), o.dpi});
    if (map_page.pages > 1 && o.page == 0)
        cli::log(0, io::display_name(o.input) + " has " + std::to_string(map_page.pages) +
                        " pages: reading page 1 (--page N reads another; --out-dir reads them all)");
    const cv::Mat& original = map_page.image;
    if (native_ppm > 0) {
        const double given_ppm = std::stod(o.px_per_metre);
        o.scale = native_ppm / given_ppm;
        if (!(o.scale <= 16))
            throw UsageError("--px-per-metre " + o.px_per_metre + " would enlarge the map " + scale_text(o.scale) +
                             " times (more than 16) to " + io::display_name(native_file) + "'s " + scale_text(native_ppm) + " px/m");
        cli::log(1, "map at " + scale_text(given_ppm) + " px/m, " + io::display_name(native_file) + "'s native scale " +
                        scale_text(native_ppm) + " px/m: resampled by " + scale_text(o.scale));
    }
    // The networks look at patches of 32 px and more: a smaller map has nothing to read.
    if (original.cols < 32 || original.rows < 32)
        throw FormatError(io::display_name(o.input), 0,
                          std::to_string(original.cols) + " x " + std::to_string(original.rows) + " px is under 32 px a side, too small for a map");
    cv::Mat image = original;
    if (o.scale != 1.0) {
        if (std::lround(original.cols * o.scale) < 32 || std::lround(original.rows * o.scale) < 32)
            throw Error(io::display_name(o.input) + ": " + std::to_string(original.cols) + " x " + std::to_string(original.rows) +
                        " at --scale " + scale_text(o.scale) + " is under 32 px a side");
        image = io::resample(original, o.scale);
        cli::log(1, "resampled to " + std::to_string(image.cols) + " x " + std::to_string(image.rows));
    }
    // The user's destinations, in the resampled map's pixels: read once, as '-' (stdin) can be read
    // only once, whichever reads (a road model, its fallbacks, the networks) then use them
    // (--nodes-from brings its own).
    std::vector<cv::Point2d> destinations;
    if (!o.destinations.empty() && o.edges.nodes_from.empty()) destinations = io::read_destinations(o.destinations);
    for (auto& d : destinations) d = to_scaled(d, o.scale);
    nlohmann::json params;
    std::string scores_png;
    Sam sam;
    std::string map_type = o.type;
    std::string mask_png;
    if (!o.road_model.empty() && o.road_default) {
        // The bundled road model's read, or the chain of its card's fallbacks, or (a sketch) the
        // node and edge networks: each read not kept says why at -v and in the provenance.
        nlohmann::json not_kept = nlohmann::json::array();
        std::string why;
        for (;;) {
            std::vector<std::string> warnings;
            why.clear();
            const roads::RoadModel& model = models.road(o.road_model);
            try {
                sam = run_road_read(image, o, destinations, params, mask_png, models, &warnings);
                const int keep = model.params.keep_pieces;  // the card's rule (sketches only)
                const Pieces p = o.type == "sketch" && keep > 0 ? pieces(sam) : Pieces{};
                if (p.count > static_cast<std::size_t>(keep))
                    why = "the road read is " + std::to_string(p.count) + " pieces (the largest " +
                          std::to_string(p.largest) + " of " + std::to_string(sam.num_nodes()) + " nodes; the model keeps " +
                          std::to_string(keep) + (keep == 1 ? " piece" : " pieces") + " at most)";
            } catch (const IoError&) {
                throw;  // a file that cannot be read (the map's destinations, the model) fails either way
            } catch (const Error& e) {
                why = e.what();  // no road in the mask
            }
            if (why.empty()) {
                for (const auto& w : warnings) cli::log(0, w);
                break;
            }
            if (params.is_object())
                for (const char* key : {"road_model", "road_threshold", "road_width_px", "free_threshold"}) params.erase(key);
            const std::string file = std::filesystem::path(o.road_model).filename().string();
            not_kept.push_back({{"model", file}, {"kept", false}, {"why", why}});
            const std::string& next = model.params.fallback;
            const bool tried = std::any_of(not_kept.begin(), not_kept.end(), [&](const auto& r) { return r["model"] == next; });
            if (!next.empty() && !tried) {  // a chain that comes back to a model it tried ends there
                cli::log(1, why + ": read with " + next + " instead (" + file + "'s card)");
                o.road_model = (std::filesystem::path(o.road_model).parent_path() / next).string();
                continue;
            }
            if (o.type != "sketch") throw Error(why);
            cli::log(1, why + ": read with the node and edge networks instead");
            o.road_model.clear();
            sam = run_nodes_stage(image, o, destinations, params, scores_png, models);
            break;
        }
        // One object where one read was not kept (what a sketch's provenance has said since
        // session 13); an array, in the order read, where several were.
        if (not_kept.size() == 1) params["road_read"] = not_kept[0];
        if (not_kept.size() > 1) params["road_read"] = not_kept;
    } else if (!o.road_model.empty()) {
        sam = run_road_read(image, o, destinations, params, mask_png, models);
        if (map_type.empty()) map_type = "satellite";
    } else if (!o.edges.nodes_from.empty()) {
        sam = read::read_nodes_from(o.edges.nodes_from);
        if (map_type.empty()) {
            map_type = sam.props().map_type;
            if (map_type.empty() && o.stage == "edges" && o.edges.model.empty())
                throw UsageError(io::display_name(o.edges.nodes_from) +
                                 " records no map type: give --type (it picks the bundled edge model) or --edge-model");
            if (!map_type.empty())
                cli::log(0, "map type " + map_type + ", as " + io::display_name(o.edges.nodes_from) + " records (--type sets it)");
        }
        io::scale_positions(sam, o.scale, image.size());
    } else {
        sam = run_nodes_stage(image, o, destinations, params, scores_png, models);
        if (map_type.empty()) {
            map_type = sam.props().map_type;
            if (o.announce_type)
                cli::log(0, "map type " + map_type + ", from the card of " + io::display_name(o.node_model) + " (--type sets it)");
        }
    }
    if (!map_type.empty()) sam.props().map_type = map_type;
    if (o.stage == "edges" && o.road_model.empty()) read::run_edge_stage(image, sam, o.edges, map_type, params, models);
    if (o.stage == "edges") {
        // Whether the read holds together (issue 15): a plan whose rooms connect is one piece.
        const auto p = pieces(sam);
        cli::log(1, "the SAM: " + std::to_string(sam.num_nodes()) + " nodes, " + std::to_string(sam.num_edges()) + " edges, " +
                        std::to_string(p.count) + (p.count == 1 ? " piece" : " pieces") + " (the largest " +
                        std::to_string(p.largest) + " nodes), " + std::to_string(p.lone_destinations) +
                        " destinations without an edge");
    }
    if (o.scale != 1.0) {
        // Back to the input's pixels: the SAM belongs to the map the user gave.
        move_nodes(sam, [&](cv::Point2d p) { return from_scaled(p, o.scale); });
        sam.props().image_width = original.cols;
        sam.props().image_height = original.rows;
        params["scale"] = o.scale;
    }
    if (native_ppm > 0) {
        params["px_per_metre"] = std::stod(o.px_per_metre);
        params["native_px_per_metre"] = native_ppm;
    }
    if (map_page.pages > 1) params["page"] = std::max(o.page, 1);
    if (map_page.dpi > 0) params["dpi"] = map_page.dpi;
    // A GeoTIFF's georeferencing, for sam-annotate export-geo: graph crs and geotransform, node geo_x/geo_y.
    if (map_page.georef) osm::set_georeference(sam, *map_page.georef);
    if (o.input != "-") sam.props().image = std::filesystem::path(o.input).filename().string();
    sam.props().provenance.tool = "sam-read";
    sam.props().provenance.version = cli::version();
    params["stage"] = o.stage;
    params["compute_threads"] = {{"torch", nn::torch_threads()}, {"blas", nn::blas_threads()}};  // what the numbers ran on
    sam.props().provenance.parameters = params.dump();
    const std::string graphml = io::to_graphml(sam);
    std::string picture;
    if (draw_out) {
        draw::DrawOptions dopt;
        dopt.title = o.input == "-" ? std::string("sam-read") : std::filesystem::path(o.input).filename().string();
        picture = draw::encode_scene(draw::sam_scene(original, sam, dopt), draw_format);
    }
    auto put = [](io::OutputFile& out, const std::string& bytes) {
        out.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        out.commit();
    };
    put(graphml_out, graphml);
    if (draw_out) put(*draw_out, picture);
    if (scores_out) put(*scores_out, scores_png);
    if (mask_out) put(*mask_out, mask_png);
    if (counts) *counts = {sam.num_nodes(), sam.num_edges()};
    return cli::exit_ok;
}

// --- batch mode ------------------------------------------------------------------------------

struct BatchItem {
    std::string image, destinations, output, type;
    int page = 0;  // a page of a multi-page PDF or TIFF (0: a single-page map, or --page)
};

// PATH with _pN before its extension: plan.graphml -> plan_p2.graphml.
std::string page_output(const std::string& path, int page) {
    std::filesystem::path p = path;
    const std::string ext = p.extension().string();
    p.replace_extension();
    return p.string() + "_p" + std::to_string(page) + ext;
}

std::string csv_field(const std::string& s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

// The maps of --manifest: CSV lines image[,destinations][,output][,type], or a header naming
// those columns; '#' comments; paths relative to the manifest's folder.
std::vector<BatchItem> read_batch_manifest(const std::string& path) {
    using namespace sam;
    const std::string name = io::display_name(path);
    const std::string base = path == "-" ? std::string() : std::filesystem::path(path).parent_path().string();
    const auto rows = io::csv_rows(io::read_all(path));
    std::vector<int> column = {0, 1, 2, 3};  // image, destinations, output, type
    std::size_t first = 0;
    if (!rows.empty()) {
        const auto& f = rows[0].fields;
        if (std::find(f.begin(), f.end(), "image") != f.end()) {
            column = io::csv_columns(f, {"image", "destinations", "output", "type"});
            first = 1;
        } else if (f.size() > 4) {
            throw FormatError(name, rows[0].line, "expected image[,destinations][,output][,type]");
        }
    }
    std::vector<BatchItem> out;
    for (std::size_t r = first; r < rows.size(); ++r) {
        const auto& f = rows[r].fields;
        const long number = rows[r].line;
        auto get = [&](int c) { return column[c] >= 0 && column[c] < static_cast<int>(f.size()) ? f[column[c]] : std::string(); };
        BatchItem item{io::manifest_path(base, get(0)), io::manifest_path(base, get(1)), io::manifest_path(base, get(2)), get(3)};
        if (item.image.empty()) throw FormatError(name, number, "no image");
        if (item.image == "-") throw FormatError(name, number, "a batch cannot read a map from stdin");
        if (!item.type.empty() && item.type != "sketch" && item.type != "floorplan" && item.type != "satellite")
            throw FormatError(name, number, "type '" + item.type + "' is not sketch, floorplan or satellite");
        out.push_back(std::move(item));
    }
    if (out.empty()) throw FormatError(name, 0, "lists no maps");
    return out;
}

// Many maps, the models loaded once; each map's outputs are its own (written only when it has
// succeeded), a failure is reported and the batch goes on. Exit 0 when every map was read (or
// skipped as done), 1 when any failed.
int run_batch(const ReadOptions& o) {
    using namespace sam;
    namespace fs = std::filesystem;
    if (!o.output.empty() && o.output != "-") throw UsageError("-o names one output: with several maps or --manifest use --out-dir");
    if (!o.scores.empty()) throw UsageError("--scores is for one map: not in a batch");
    if (!o.road_mask.empty()) throw UsageError("--road-mask is for one map: not in a batch");
    if (!o.destinations.empty()) throw UsageError("--destinations is for one map: in a batch give each map's in the --manifest");
    if (!o.edges.nodes_from.empty()) throw UsageError("--nodes-from is for one map: not in a batch");
    if (!o.draw.empty() && o.draw != "png" && o.draw != "svg")
        throw UsageError("in a batch --draw takes the picture format, png or svg (each map's picture goes beside its SAM)");
    if (o.skip_existing && o.overwrite) throw UsageError("--skip-existing and --overwrite contradict each other");
    if (!o.out_dir.empty() && !fs::is_directory(o.out_dir)) throw IoError(o.out_dir + ": --out-dir is not a folder");
    if (!o.out_dir.empty() && ::access(o.out_dir.c_str(), W_OK | X_OK) != 0) throw IoError(o.out_dir + ": --out-dir is not writable");
    std::vector<BatchItem> items;
    for (const auto& in : o.inputs) {
        if (in == "-") throw UsageError("a batch cannot read a map from stdin");
        items.push_back({in, {}, {}, {}});
    }
    if (!o.manifest.empty())
        for (auto& item : read_batch_manifest(o.manifest)) items.push_back(std::move(item));
    if (items.empty()) throw UsageError("no maps to read");
    if (o.type.empty() && o.node_model.empty())
        for (const auto& item : items)
            if (item.type.empty())
                throw UsageError(item.image + ": no map type: give --type sketch, floorplan or satellite, a manifest type column, or a --model");
    // A PDF or multi-page TIFF is one map per page, DIR/<stem>_p1.graphml ... (--page N: that
    // page alone). A file that cannot be opened stays one item: its read reports the fault.
    if (o.page == 0) {
        std::vector<BatchItem> pages;
        for (auto& item : items) {
            int count = 1;
            try {
                count = osm::count_pages(item.image);
            } catch (const std::exception&) {
            }
            for (int p = 1; p <= count; ++p) {
                BatchItem page_item = item;
                if (count > 1) {
                    page_item.page = p;
                    if (!page_item.output.empty()) page_item.output = page_output(page_item.output, p);
                }
                pages.push_back(std::move(page_item));
            }
        }
        items = std::move(pages);
    }
    std::map<std::string, std::string> writer;  // output -> the map writing it
    for (auto& item : items) {
        if (item.output.empty()) {
            if (o.out_dir.empty())
                throw UsageError(item.image + ": no output named: give --out-dir (or the manifest's output column)");
            item.output = (fs::path(o.out_dir) / (fs::path(item.image).stem().string() + ".graphml")).string();
            if (item.page > 0) item.output = page_output(item.output, item.page);
        }
        std::error_code ec;
        const std::string key = fs::weakly_canonical(item.output, ec).string();
        if (auto [at, fresh] = writer.emplace(key.empty() ? item.output : key, item.image); !fresh)
            throw UsageError(item.output + ": written by two maps, " + at->second + " and " + item.image);
    }
    // The report is written as the batch goes, a line per map, so that an interrupted batch's
    // report says where it stopped.
    std::ofstream report_file;
    std::ostream* report = nullptr;
    const bool report_csv = fs::path(o.report).extension() == ".csv";
    if (o.report == "-") {
        report = &std::cout;
    } else if (!o.report.empty()) {
        cli::require_new_output(o.report, o.overwrite);
        if (writer.count(fs::weakly_canonical(o.report).string())) throw UsageError(o.report + ": --report is also a map's output");
        report_file.open(o.report, std::ios::binary | std::ios::trunc);
        if (!report_file) throw IoError(o.report + ": cannot open for writing: " + std::strerror(errno));
        report = &report_file;
    }
    if (report && report_csv) *report << "input,output,status,nodes,edges,seconds,error\n" << std::flush;

    // --threads maps side by side, each on one thread (nn::parallel_tasks inside a task runs in
    // turn): the bytes of each map are its own either way, and the report keeps the maps' order.
    nn::set_threads(o.threads);
    read::ModelCache models;
    // Maps without a type take the --model card's: said once here, not once a map.
    const bool card_type = o.type.empty() && std::any_of(items.begin(), items.end(), [](const BatchItem& i) { return i.type.empty(); });
    if (card_type)
        cli::log(0, "map type " + models.node(o.node_model).params.map_type + ", from the card of " + io::display_name(o.node_model) +
                        " (--type sets it)");
    const bool progress = cli::stderr_is_tty() && cli::log_enabled(0) && !cli::log_enabled(1);
    const auto start = std::chrono::steady_clock::now();
    struct Outcome {
        bool finished = false;
        std::string status, error;
        ReadCounts counts;
        double seconds = 0;
    };
    std::vector<Outcome> outcomes(items.size());
    std::mutex lock;  // outcomes, the report, the counters and stderr
    std::size_t done = 0, failed = 0, skipped = 0, emitted = 0;
    auto clear_progress = [&] {
        if (progress) std::cerr << "\r\033[K";
    };
    auto emit = [&](std::size_t i) {  // under the lock, in the maps' order
        const auto& item = items[i];
        const auto& r = outcomes[i];
        if (report) {
            if (report_csv) {
                *report << csv_field(item.image) << ',' << csv_field(item.output) << ',' << r.status << ','
                        << (r.status == "ok" ? std::to_string(r.counts.nodes) : "") << ','
                        << (r.status == "ok" ? std::to_string(r.counts.edges) : "") << ',' << r.seconds << ','
                        << csv_field(r.error) << '\n';
            } else {
                nlohmann::ordered_json j = {{"input", item.image}, {"output", item.output}, {"status", r.status}};
                if (item.page > 0) j["page"] = item.page;
                if (r.status == "ok") {
                    j["nodes"] = r.counts.nodes;
                    j["edges"] = r.counts.edges;
                }
                j["seconds"] = r.seconds;
                if (!r.error.empty()) j["error"] = r.error;
                *report << j.dump() << '\n';
            }
            report->flush();
        }
        if (!progress && r.status != "failed") {
            std::ostringstream line;
            line << "map " << i + 1 << "/" << items.size() << " " << item.image;
            if (item.page > 0) line << " page " << item.page;
            line << ": " << r.status;
            if (r.status == "ok") line << ", " << r.counts.nodes << " nodes, " << r.counts.edges << " edges";
            line << ", " << std::fixed << std::setprecision(2) << r.seconds << " s";
            cli::log(1, line.str());
        }
    };
    nn::parallel_tasks(items.size(), [&](std::size_t i) {
        const auto& item = items[i];
        ReadOptions m = o;
        m.input = item.image;
        m.output = item.output;
        m.destinations = item.destinations;
        if (item.page > 0) m.page = item.page;
        if (!item.type.empty()) m.type = item.type;
        m.announce_type = false;
        m.draw.clear();
        if (!o.draw.empty()) {
            fs::path pic = item.output;
            if (pic.extension() == ".graphml") pic.replace_extension();
            m.draw = pic.string() + ".sam." + o.draw;
        }
        Outcome r;
        r.status = "ok";
        const auto t0 = std::chrono::steady_clock::now();
        std::error_code ec;
        if (o.skip_existing && fs::exists(m.output, ec)) {
            r.status = "skipped";
        } else {
            try {
                read_map(m, models, &r.counts);
            } catch (...) {
                r.status = "failed";
                r.error = cli::current_error_message();
            }
        }
        r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        r.finished = true;
        const std::lock_guard guard(lock);
        ++done;
        if (r.status == "failed") {
            ++failed;
            clear_progress();
            std::cerr << "sam-read: error: " << r.error << '\n';
        }
        if (r.status == "skipped") ++skipped;
        outcomes[i] = std::move(r);
        while (emitted < items.size() && outcomes[emitted].finished) emit(emitted++);
        if (progress) {
            const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            std::cerr << "\r\033[Ksam-read: " << cli::progress_text(done, items.size(), elapsed, "maps") << ", " << failed
                      << " failed" << std::flush;
        }
    });
    clear_progress();
    std::ostringstream summary;
    summary << (done - failed - skipped) << " of " << items.size() << " maps read";
    if (skipped) summary << ", " << skipped << " skipped (output exists)";
    summary << ", " << failed << " failed";
    cli::log(0, summary.str());
    if (report_file.is_open()) {
        report_file.close();
        if (!report_file) throw IoError(o.report + ": write failed");
    }
    return failed ? cli::exit_error : cli::exit_ok;
}

int run(ReadOptions o) {
    const bool batch = o.inputs.size() > 1 || !o.out_dir.empty() || !o.manifest.empty() || !o.report.empty() || o.skip_existing;
    if (batch) return run_batch(o);
    o.input = o.inputs.empty() ? "-" : o.inputs.front();
    if (o.output.empty()) o.output = "-";
    sam::nn::set_threads(o.threads);
    sam::read::ModelCache models;
    return read_map(o, models);
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Reads a map image into a Scene Action Map (GraphML on stdout or -o).\n"
                 "Exit codes: 0 ok, 1 runtime/data error, 2 usage error.",
                 "sam-read"};
    sam::cli::CommonOptions common;
    sam::cli::add_common_options(app, common);
    ReadOptions o;
    app.add_option("input", o.inputs, "Map image file, or - for stdin (several with --out-dir: a batch)");
    app.add_option("-o,--output", o.output, "GraphML output, - for stdout")->capture_default_str();
    app.add_option("--stage", o.stage, "Last stage to run: nodes or edges")->capture_default_str();
    app.add_option("--type", o.type,
                   "Map type (sketch, floorplan, satellite): picks the bundled node and edge models and the post-processing.\n"
                   "Required unless the --model card or the --nodes-from graph gives it (then logged)")
        ->check(CLI::IsMember({"sketch", "floorplan", "satellite"}));
    sam::read::add_edge_options(app, o.edges);
    app.add_option("--model,--node-model", o.node_model,
                   "Node model file (sam-train-export node; default: the bundled model of --type)");
    app.add_option("--destinations", o.destinations, "Destination nodes: GraphML or text of 'x y' pixel positions");
    using sam::cli::finite_range;
    app.add_option("--threshold", o.nodes.threshold, "beta_cp (default: the model's)")->check(finite_range(0, 1));
    app.add_option("--grid-step", o.nodes.grid_step, "Grid step in pixels (default: the model's)")->check(finite_range(0, 1000, true));
    app.add_option("--cluster-radius", o.nodes.cluster_radius, "Cluster radius in pixels (default: the model's)")
        ->check(finite_range(0, 100000, true));
    app.add_option("--min-cluster-size", o.nodes.min_cluster_size, "Drop clusters with fewer grid points")
        ->capture_default_str()
        ->check(CLI::Range(1, 1000000));
    app.add_option("--refine", o.nodes.refine, "Dense scoring: shift-and-stitch passes per axis (1, 2 or 4: divides the stride)")
        ->capture_default_str()
        ->check(CLI::IsMember({1, 2, 4}));
    app.add_option("--views", o.nodes.views, "Dense scoring: dihedral test-time views 1, 2, 4 or 8 (default: the model's)")
        ->check(CLI::IsMember({1, 2, 4, 8}));
    app.add_flag("--per-patch", o.per_patch, "Score each grid point with its own patch (reference algorithm; slow)");
    sam::cli::add_threads_option(app, o.threads, "Forward passes run side by side (speed and memory, never the result: each runs on one thread)");
    auto* scale_option = app.add_option("--scale", o.scale,
                   "Resample the map by this factor before reading it (a map drawn finer or coarser than the models' maps);\n"
                   "the SAM stays in the map's own pixels")
        ->capture_default_str()
        ->check(finite_range(0, 16, true));
    app.add_option("--px-per-metre", o.px_per_metre,
                   "The map's scale in pixels per metre: resampled to the model's native scale (its card's native_scale)\n"
                   "before reading; the SAM stays in the map's own pixels. Not with --scale")
        ->check(finite_range(0, 1e6, true))
        ->excludes(scale_option);
    app.add_option("--page", o.page,
                   "Page of a PDF or multi-page TIFF to read (default: page 1; a batch with --out-dir reads every page,\n"
                   "DIR/<stem>_p1.graphml ...; --page N there reads page N of each)")
        ->check(CLI::Range(1, 100000));
    app.add_option("--dpi", o.dpi, "Rasterise a PDF at this resolution (dots per inch)")
        ->capture_default_str()
        ->check(finite_range(10, 1200));
    app.add_option("--scores", o.scores, "Also write phi_node's score grid as a heat map over the map (.png, - = stdout)");
    app.add_option("--road-model", o.road_model,
                   "Read the whole map through this road model (sam-train-export road): road mask -> "
                   "the reference's SAM rules, spanning --destinations; replaces the node and edge networks "
                   "(default with --type satellite, floorplan or sketch: the bundled satellite_road.pt, floorplan_road.pt "
                   "or sketch_road.pt; a read that reaches no destination's road, or a sketch's in more pieces than its card keeps, "
                   "gives way to the model its card names (floorplan_road.pt: floorplan_road_full.pt), then for a sketch "
                   "to the networks; 'none': the networks)");
    app.add_option("--road-threshold", o.road_threshold, "Road probability threshold (default: the road model's)")
        ->check(finite_range(0, 1));
    app.add_option("--road-mask", o.road_mask, "Also write the road mask read with --road-model (.png, - = stdout)");
    app.add_option("--draw", o.draw, "Also draw the SAM over the map into this picture (.png or .svg, - = stdout)");
    app.add_flag("--overwrite", o.overwrite, "Replace existing output files");
    auto* batch = app.add_option_group("Batch", "Many maps in one process (the models load once)");
    batch->add_option("--out-dir", o.out_dir, "Write each map's SAM to DIR/<stem>.graphml (any number of maps)");
    batch->add_option("--manifest", o.manifest,
                      "CSV of maps: image[,destinations][,output][,type] a line, or a header naming those columns ('-' = stdin)");
    batch->add_option("--report", o.report, "Also write a line per map: input, output, status, nodes, edges, seconds, error\n"
                                            "(CSV for a .csv name, else JSON lines; '-' = stdout)");
    batch->add_flag("--skip-existing", o.skip_existing, "Leave maps whose output exists (a finished map of an interrupted batch)");
    sam::cli::examples::add_footers(app);  // docs/man/sam-read.md, EXAMPLES
    return sam::cli::run(app, argc, argv, [&] {
        sam::cli::set_log_options(common, "sam-read");
        return run(o);
    });
}
