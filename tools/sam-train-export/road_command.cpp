#include "road_command.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "sam/cli/runner.hpp"
#include "sam/error.hpp"
#include "sam/io/map_list.hpp"

namespace sam::train_export {

namespace {
std::vector<io::AnnotatedMap> load_all(const std::vector<std::string>& sources, const std::vector<std::string>& exclude = {}) {
    std::vector<io::AnnotatedMap> out;
    std::vector<bool> used(exclude.size(), false);
    for (const auto& s : sources)
        for (const auto& e : io::list_maps(s)) {
            const std::string stem = std::filesystem::path(e.image).stem().string();
            const auto it = std::find(exclude.begin(), exclude.end(), stem);
            if (it != exclude.end()) {
                used[static_cast<std::size_t>(it - exclude.begin())] = true;
                continue;
            }
            out.push_back(io::load_map(e, "satellite"));
        }
    for (std::size_t i = 0; i < exclude.size(); ++i)
        if (!used[i]) throw UsageError("--exclude: no map named '" + exclude[i] + "'");
    return out;
}
}  // namespace

void RoadCommand::setup(CLI::App& app) {
    app.add_option("--data", m_data, "Training maps: reference-layout directory or .csv/.json manifest (repeatable)")->required();
    app.add_option("--exclude", m_exclude, "Names (image stems) of --data maps to leave out");
    app.add_option("--val", m_val, "Validation maps (same forms): pixel precision/recall and the tuned threshold go into the card");
    app.add_option("-o,--output", m_output, "Model file to write")->required();
    app.add_flag("--overwrite", m_overwrite, "Replace an existing output file");
    app.add_option("--steps", m_train.steps, "Training steps")->check(CLI::Range(1, 10000000))->capture_default_str();
    app.add_option("--batch", m_train.batch, "Crops per step")->check(CLI::Range(1, 4096))->capture_default_str();
    app.add_option("--crop", m_train.crop, "Crop size in px at the model's scale (a multiple of 8)")
        ->check(CLI::Range(8, 4096))->capture_default_str();
    app.add_option("--lr", m_train.lr, "Learning rate (Adam, cosine decay)")->check(CLI::Range(1e-6, 1.0))->capture_default_str();
    app.add_option("--pos-weight", m_train.pos_weight, "Loss weight of road pixels")->check(CLI::Range(0.01, 100.0))->capture_default_str();
    app.add_option("--scale", m_train.params.input_scale, "Input scale: maps are resized by this (after a manifest's scale)")
        ->check(CLI::Range(0.01, 8.0))->capture_default_str();
    app.add_option("--positive", m_train.params.positive_px, "Pixels within this of an annotated edge are road (px at the model's scale)")
        ->check(CLI::Range(0.5, 100.0))->capture_default_str();
    app.add_option("--ignore", m_train.params.ignore_px, "... and up to this, not scored")->check(CLI::Range(0.5, 200.0))->capture_default_str();
    app.add_option("--road-width", m_train.params.road_width_px,
                   "Road width from-mask uses when reading (px at the model's scale; 0 = estimate from the mask)")
        ->check(CLI::Range(0.0, 1000.0))->capture_default_str();
    app.add_flag("--centre-lines", m_train.params.centre_lines,
                 "Target: the lines between junction centres (clusters collapsed), not the SAM's edges "
                 "(floor-plans, sketches: clusters as wide as a corridor)");
    app.add_flag("--free-space-width", m_train.params.free_space_width,
                 "Reading: arm offsets from the width of the map's free space around each road, not the mask's");
    app.add_option("--free-threshold", m_train.params.free_threshold, "Reading: pixels brighter than this are free space (0-254)")
        ->check(CLI::Range(0, 254))->capture_default_str();
    app.add_option("--node-k", m_train.params.node_k,
                   "Reading: arm changepoints at node-k x the arm width from a junction centre (0 = from-mask's default)")
        ->check(CLI::Range(0.0, 10.0))->capture_default_str();
    app.add_option("--channels", m_train.net.channels, "Channels per encoder level (each level halves the size)")->capture_default_str();
    app.add_option("--seed", m_train.seed, "Random seed")->capture_default_str();
    app.add_flag("!--no-tune", m_tune, "Keep --threshold instead of tuning it on --val");
    app.add_option("--threshold", m_train.params.threshold, "Road probability threshold (tuned on --val unless --no-tune)")
        ->check(CLI::Range(0.0, 1.0))->capture_default_str();
    m_provenance.setup(app);
}

int RoadCommand::run() {
    cli::require_new_output(m_output, m_overwrite);
    m_provenance.resolve_date();
    if (m_train.params.ignore_px < m_train.params.positive_px) throw UsageError("--ignore must be at least --positive");
    if (m_train.net.channels.size() < 2 || m_train.net.channels.size() > 6) throw UsageError("--channels: give 2 to 6 levels");
    if (m_train.crop % m_train.net.multiple() != 0)
        throw UsageError("--crop must be a multiple of " + std::to_string(m_train.net.multiple()));
    const auto maps = load_all(m_data, m_exclude);
    const auto vmaps = load_all(m_val);
    cli::log(0, "training a road model on " + std::to_string(maps.size()) + " maps");
    const bool tty = cli::stderr_is_tty();
    m_train.progress = [&](const roads::RoadTrainProgress& p) {
        if (!tty && p.step != p.steps && p.step % 100 != 0) return;
        char line[160];
        std::snprintf(line, sizeof line, "step %d/%d loss %.4f elapsed %.0fs eta %.0fs", p.step, p.steps, p.loss, p.elapsed_s, p.eta_s);
        if (tty) std::cerr << "\r" << line << "\033[K" << (p.step == p.steps ? "\n" : "") << std::flush;
        else cli::log(0, line);
    };
    roads::RoadModel model = roads::train_road_model(maps, m_train);
    if (!vmaps.empty()) {
        const auto v = roads::validate_road_model(model, vmaps, m_tune);
        model.card["validation"] = {{"maps", v.maps}, {"threshold", v.threshold}, {"tuned", m_tune},
                                    {"pixel_precision", v.precision}, {"pixel_recall", v.recall}, {"pixel_f1", v.f1}};
        char line[200];
        std::snprintf(line, sizeof line, "validation on %zu maps: threshold %.2f pixel precision %.3f recall %.3f F1 %.3f",
                      v.maps.size(), v.threshold, v.precision, v.recall, v.f1);
        cli::log(0, line);
    }
    model.card["tool"] = std::string("sam-train-export ") + cli::version();
    std::vector<std::string> names, vnames;
    for (const auto& m : maps) names.push_back(m.name);
    for (const auto& m : vmaps) vnames.push_back(m.name);
    // The maps' own type (the SAMs record it); satellite when they do not.
    std::string type = "satellite";
    if (!maps.empty() && !maps.front().sam.props().map_type.empty()) type = maps.front().sam.props().map_type;
    io::set_model_provenance(model.card,
                             m_provenance.make("Research: the road probability of " + type + " maps like its training data, "
                                               "for sam-read --road-model (the whole read through a road mask)",
                                               map_training_data(type, m_data, m_exclude, names, m_val, vnames)));
    model.save(m_output, m_overwrite);
    return cli::exit_ok;
}

}  // namespace sam::train_export
