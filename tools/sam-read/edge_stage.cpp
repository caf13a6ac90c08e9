#include "edge_stage.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "sam/cli/runner.hpp"
#include "sam/edges/phi_edge.hpp"
#include "sam/edges/refine.hpp"
#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/model_dir.hpp"

namespace sam::read {

void add_edge_options(CLI::App& app, EdgeStageOptions& o) {
    app.add_option("--edge-model", o.model, "Edge model file (default: the bundled model of --type)");
    app.add_option("--nodes-from", o.nodes_from,
                   "Take the nodes of this GraphML instead of predicting them (its edges are dropped)");
    app.add_option("--edge-threshold", o.threshold, "Assignment threshold (default: the model's)")->check(cli::finite_range(0, 1));
    app.add_option("--edge-scales", o.scales, "Run only these scales of the edge model (0 = smallest window)")
        ->delimiter(',');
    app.add_option("--edge-batch", o.batch, "Nodes per phi_edge forward pass")->capture_default_str()->check(CLI::Range(1, 65536));
    app.add_option("--max-detour", o.max_detour,
                   "Drop edges whose path through free space (no ink) is longer than this times their length; "
                   "0 = no check (default: 2, satellite 0)")
        ->check(cli::finite_range(0, 1000));
    app.add_option("--ink-threshold", o.ink_threshold,
                   "Grey level below which a pixel is ink, for --max-detour (default: 100, floorplan 50)")
        ->check(CLI::Range(0, 255));
    app.add_flag("--turn-check", o.turn_check,
                 "Swap turn-left/turn-right labels that lie on the other side of the node's heading");
    app.add_flag("--no-corridors", o.no_corridors,
                 "Do not join nodes that face each other down a free straight corridor with go-forward edges");
    app.add_flag("--keep-isolated", o.keep_isolated, "Keep predicted changepoints that no edge reaches");
    app.add_flag("--no-refine", o.no_refine, "No post-processing beyond the structural constraint (the options above off)");
}

std::string default_model(const std::string& map_type, const std::string& network) {
    const std::string file = (map_type.empty() ? std::string("sketch") : map_type) + "_" + network + ".pt";
    std::string path;
    try {
        path = io::find_model_file(file);
    } catch (const IoError& e) {
        throw IoError(std::string(e.what()) + "; give --" + network + "-model");
    }
    cli::log(1, "bundled " + network + " model " + path);
    return path;
}

Sam read_nodes_from(const std::string& path) {
    Sam sam = io::read_graphml(path);
    io::require_finite_positions(sam, io::display_name(path));
    clear_edges(sam);
    return sam;
}

nodes::NodeModel& ModelCache::node(const std::string& path) {
    const std::lock_guard lock(m_lock);
    auto& slot = m_node[path];
    if (!slot) slot = std::make_unique<nodes::NodeModel>(nodes::NodeModel::load(path));
    return *slot;
}

edges::LoadedEdgeModel& ModelCache::edge(const std::string& path) {
    const std::lock_guard lock(m_lock);
    auto& slot = m_edge[path];
    if (!slot) slot = std::make_unique<edges::LoadedEdgeModel>(edges::load_edge_model(path));
    return *slot;
}

roads::RoadModel& ModelCache::road(const std::string& path) {
    const std::lock_guard lock(m_lock);
    auto& slot = m_road[path];
    if (!slot) slot = std::make_unique<roads::RoadModel>(roads::RoadModel::load(path));
    return *slot;
}

void run_edge_stage(const cv::Mat& image, Sam& sam, const EdgeStageOptions& o, const std::string& map_type,
                    nlohmann::json& params, ModelCache& models) {
    const std::string path = o.model.empty() ? default_model(map_type, "edge") : o.model;
    auto& model = models.edge(path);
    edges::PredictOptions po;
    po.threshold = o.threshold;
    po.batch = o.batch;
    po.only_scales = o.scales;
    for (int s : o.scales)
        if (s < 0 || static_cast<std::size_t>(s) >= model.model->size())
            throw UsageError("--edge-scales: the model has " + std::to_string(model.model->size()) + " scales");
    auto ro = edges::refine_defaults(map_type);
    if (o.max_detour >= 0) ro.max_detour = o.max_detour;
    if (o.ink_threshold >= 0) ro.space.ink_threshold = o.ink_threshold;
    if (o.turn_check) ro.turn_sides = true;
    if (o.keep_isolated || !o.nodes_from.empty()) ro.drop_isolated = false;
    if (o.no_corridors) ro.corridors = false;
    if (o.no_refine) {
        ro.corridors = false;
        ro.max_detour = 0;
        ro.turn_sides = false;
        ro.drop_isolated = false;
    }
    edges::FreeSpace space;
    std::size_t on_ink = 0;
    if (ro.max_detour > 0) {
        space = edges::FreeSpace(image, ro.space);
        on_ink = edges::nodes_on_ink(space, sam);
        if (2 * on_ink > sam.num_nodes()) {
            cli::log(1, std::to_string(on_ink) + " of " + std::to_string(sam.num_nodes()) +
                            " nodes lie on ink: its lines look like paths, not walls, so no free-space check");
        } else {
            po.free_space = &space;
            po.max_detour = ro.max_detour;
        }
    }
    const auto st = edges::predict_edges(model, image, sam, po);
    const std::size_t relabelled = ro.turn_sides ? edges::correct_turn_sides(sam, ro.side_threshold) : 0;
    // After the free-space check, so only where the map's ink bounds the paths.
    const std::size_t corridors = ro.corridors && po.free_space ? edges::complete_corridors(sam, space, ro.corridor) : 0;
    const std::size_t isolated = ro.drop_isolated ? edges::drop_isolated_changepoints(sam) : 0;
    std::ostringstream msg;
    msg << st.predicted << " edges predicted, " << st.reverse_added << " reverse edges added, " << st.removed
        << " removed by the structural constraint; " << st.blocked << " candidates through ink dropped, " << relabelled
        << " turn sides corrected, " << corridors << " corridor edges added, " << isolated << " changepoints without edges dropped";
    cli::log(1, msg.str());
    nlohmann::json windows = nlohmann::json::array();
    for (const auto& s : model.model->scale_options()) windows.push_back(s.crop.window);
    params["edges"] = {{"model", std::filesystem::path(path).filename().string()},
                       {"map_type", model.card.value("map_type", std::string())},
                       {"windows", windows},
                       {"scales_run", o.scales},
                       {"threshold", o.threshold >= 0 ? o.threshold : model.threshold},
                       {"seed", model.card.contains("training") ? model.card["training"].value("seed", 0) : 0},
                       {"per_scale_candidates", st.per_scale_candidates},
                       {"per_scale_kept", st.per_scale_kept},
                       {"predicted", st.predicted},
                       {"reverse_added", st.reverse_added},
                       {"removed_by_constraint", st.removed},
                       {"refine",
                        {{"max_detour", ro.max_detour},
                         {"nodes_on_ink", on_ink},
                         {"free_space_checked", po.free_space != nullptr},
                         {"ink_threshold", ro.space.ink_threshold},
                         {"blocked", st.blocked},
                         {"turn_sides", ro.turn_sides},
                         {"turn_sides_corrected", relabelled},
                         {"corridors", ro.corridors && po.free_space != nullptr},
                         {"corridor_edges_added", corridors},
                         {"drop_isolated", ro.drop_isolated},
                         {"isolated_dropped", isolated}}}};
    if (!o.nodes_from.empty()) params["nodes_from"] = std::filesystem::path(o.nodes_from).filename().string();
}

}  // namespace sam::read
