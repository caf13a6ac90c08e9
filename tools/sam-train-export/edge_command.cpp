#include "edge_command.hpp"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "sam/cli/runner.hpp"
#include "sam/edges/phi_edge.hpp"
#include "sam/error.hpp"
#include "sam/nn/model_file.hpp"
#include "sam/nn/runtime.hpp"

namespace sam::train_export {

void EdgeCommand::setup(CLI::App& app) {
    app.add_option("--type", m_type, "Map type: sketch, floorplan or satellite (sets the scale defaults)")
        ->check(CLI::IsMember({"sketch", "floorplan", "satellite"}))
        ->capture_default_str();
    app.add_option("--data", m_data, "Annotated maps: reference-layout directory or .json manifest (repeatable)")->required();
    app.add_option("--val", m_val, "Validation maps (same forms): (B)/(C) metrics go into the card");
    app.add_option("--val-maps", m_val_names, "Names of --data maps to hold out for validation instead");
    app.add_option("--exclude", m_exclude, "Names of maps to leave out of --data");
    app.add_option("-o,--output", m_output, "Model file to write")->required();
    app.add_flag("--overwrite", m_overwrite, "Replace an existing output file");
    app.add_option("--windows", m_windows, "Crop windows in map pixels, one network each (default by --type)")->delimiter(',');
    app.add_option("--min-distance", m_min_distance, "Per window: neighbours nearer than this are left to smaller windows")
        ->delimiter(',');
    app.add_option("--input-size", m_input_size, "Network input side, pixels")->capture_default_str();
    app.add_option("--k", m_k, "Neighbours per node")->capture_default_str();
    app.add_option("--encoding", m_encoding, "Neighbour encoding: stacked ((3+K) channels) or per_neighbour (K x 4)")
        ->capture_default_str();
    app.add_option("--width", m_width, "MobileNetV2 width multiplier")->capture_default_str();
    app.add_flag("--no-supcon", m_no_supcon, "Skip SupCon pre-training");
    app.add_option("--supcon-steps", m_train.supcon_steps, "SupCon steps per network")->capture_default_str();
    app.add_option("--steps", m_train.steps, "Assignment-loss steps per network")->capture_default_str();
    app.add_option("--batch", m_train.batch, "Batch size (nodes)")->capture_default_str();
    app.add_option("--lr", m_train.lr, "Fine-tuning learning rate (Adam)")->capture_default_str();
    app.add_option("--supcon-lr", m_train.supcon_lr, "SupCon learning rate (Adam)")->capture_default_str();
    app.add_option("--jitter", m_train.augment.jitter, "Centre jitter radius, map pixels")->capture_default_str();
    app.add_option("--node-noise", m_train.augment.node_noise,
                   "Fraction of samples whose nodes look like the node stage's (the four options below)")
        ->capture_default_str();
    app.add_option("--node-jitter", m_train.augment.node_jitter, "Node position noise, px per axis (Gaussian sigma)")
        ->capture_default_str();
    app.add_option("--node-drop", m_train.augment.node_drop, "Probability that a neighbour changepoint is missing")
        ->capture_default_str();
    app.add_option("--node-spurious", m_train.augment.node_spurious,
                   "Probability of a spurious changepoint next to each changepoint")->capture_default_str();
    app.add_option("--spurious-distance", m_spurious, "Spurious changepoints' distance range MIN,MAX px")
        ->delimiter(',')->expected(2);
    app.add_option("--budget", m_budget_s, "Seconds per network (0 = no limit)")->capture_default_str();
    app.add_option("--threshold", m_threshold, "Assignment threshold stored in the card")->capture_default_str();
    app.add_option("--seed", m_train.seed, "Random seed")->capture_default_str();
    m_provenance.setup(app);
    cli::add_threads_option(app, m_threads, "Forward passes run side by side in validation (speed, never the result: each operation runs on one thread)");
}

int EdgeCommand::run() {
    cli::require_new_output(m_output, m_overwrite);
    m_provenance.resolve_date();  // a bad --date fails before training
    if (!m_val_names.empty() && !m_val.empty()) throw UsageError("give --val or --val-maps, not both");
    edges::Encoding enc;
    try {
        enc = edges::parse_encoding(m_encoding);
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    if (m_windows.empty()) m_windows = m_type == "satellite" ? std::vector<int>{150, 400} : std::vector<int>{200, 400};
    if (!m_min_distance.empty() && m_min_distance.size() != m_windows.size())
        throw UsageError("--min-distance needs one value per window");
    if (m_k < 1 || m_input_size < 16) throw UsageError("--k must be >= 1 and --input-size >= 16");
    {
        const auto& a = m_train.augment;
        auto prob = [](double x) { return x >= 0 && x <= 1; };
        if (!prob(a.node_noise) || !prob(a.node_drop) || !prob(a.node_spurious) || !(a.node_jitter >= 0))
            throw UsageError("--node-noise, --node-drop and --node-spurious must be in [0, 1], --node-jitter >= 0");
        if (!m_spurious.empty()) {
            if (!(m_spurious[0] >= 0) || !(m_spurious[1] >= m_spurious[0]))
                throw UsageError("--spurious-distance needs 0 <= MIN <= MAX");
            m_train.augment.spurious_min = m_spurious[0];
            m_train.augment.spurious_max = m_spurious[1];
        }
    }
    nn::set_threads(m_threads);

    std::vector<edges::EdgeTrainMap> maps, vmaps;
    for (const auto& d : m_data)
        for (auto& m : edges::load_edge_maps(d, m_type)) maps.push_back(std::move(m));
    try {
        if (!m_exclude.empty()) maps = edges::select_edge_maps(maps, m_exclude, false);
        if (!m_val_names.empty()) {
            vmaps = edges::select_edge_maps(maps, m_val_names, true);
            maps = edges::select_edge_maps(maps, m_val_names, false);
        }
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    for (const auto& d : m_val)
        for (auto& m : edges::load_edge_maps(d, m_type)) vmaps.push_back(std::move(m));
    if (maps.empty()) throw UsageError("no training maps left");
    const auto behaviours = maps.front().gt.behaviours();
    for (const auto& m : maps)
        if (!(m.gt.behaviours() == behaviours)) throw Error(m.name + ": behaviour set differs from " + maps.front().name + "'s");

    nlohmann::json names = nlohmann::json::array(), vnames = nlohmann::json::array();
    for (const auto& m : maps) names.push_back(m.name);
    for (const auto& m : vmaps) vnames.push_back(m.name);
    cli::log(0, "training a " + m_type + " edge model on " + std::to_string(maps.size()) + " maps (" + names.dump() +
                    "), " + std::to_string(m_windows.size()) + " scales");

    std::vector<edges::PhiEdge> nets;
    nlohmann::json scales = nlohmann::json::array();
    const bool tty = cli::stderr_is_tty();
    double total_s = 0;
    for (std::size_t i = 0; i < m_windows.size(); ++i) {
        auto o = m_train;
        o.supcon = !m_no_supcon;
        o.net.crop.window = m_windows[i];
        o.net.crop.input_size = m_input_size;
        o.net.crop.k = m_k;
        o.net.crop.encoding = enc;
        o.net.crop.min_distance = m_min_distance.empty() ? 0.0 : m_min_distance[i];
        o.net.width_mult = m_width;
        o.net.num_behaviours = static_cast<int>(behaviours.size());
        o.time_budget_s = m_budget_s;
        o.seed = m_train.seed + i;
        const std::string tag = "window " + std::to_string(m_windows[i]);
        edges::EdgeTrainReport rep;
        auto net = edges::train_phi_edge(maps, o, &rep, [&](const std::string& phase, int step, int steps, double loss) {
            if (!tty && step != steps && step % 100 != 0) return;
            char line[200];
            std::snprintf(line, sizeof line, "%s %s %d/%d loss %.4f", tag.c_str(), phase.c_str(), step, steps, loss);
            if (tty) std::cerr << "\r" << line << "\033[K" << std::flush;
            else cli::log(0, line);
        });
        if (tty) std::cerr << "\n";
        total_s += rep.seconds;
        cli::log(0, tag + ": " + std::to_string(rep.supcon_steps_done) + " SupCon + " + std::to_string(rep.steps_done) +
                        " assignment steps in " + std::to_string(rep.seconds) + " s, loss " + std::to_string(rep.loss));
        scales.push_back({{"window", m_windows[i]},
                          {"seed", o.seed},
                          {"supcon", o.supcon},
                          {"supcon_steps", rep.supcon_steps_done},
                          {"supcon_loss", rep.supcon_loss},
                          {"steps", rep.steps_done},
                          {"loss", rep.loss},
                          {"seconds", rep.seconds}});
        nets.push_back(net);
    }
    edges::EdgeModel model(nets);
    std::vector<edges::PhiEdgeOptions> opts;
    for (auto& n : nets) opts.push_back(n->options());
    nlohmann::json card = {{"model_type", "edge"},
                           {"map_type", m_type},
                           {"architecture", edges::edge_architecture(opts)},
                           {"behaviours", behaviours.to_spec()},
                           {"threshold", m_threshold},
                           {"sinkhorn", {{"train_iterations", m_train.sinkhorn_iterations}, {"inference", "to convergence"}}},
                           {"training",
                            {{"maps", names},
                             {"seed", m_train.seed},
                             {"batch", m_train.batch},
                             {"lr", m_train.lr},
                             {"supcon_lr", m_train.supcon_lr},
                             {"temperature", m_train.temperature},
                             {"augment",
                              {{"rotation", "uniform +-180 deg"},
                               {"scale", {m_train.augment.min_scale, m_train.augment.max_scale}},
                               {"mirror", m_train.augment.mirror},
                               {"jitter_px", m_train.augment.jitter},
                               {"colour", m_train.augment.colour},
                               {"node_noise", m_train.augment.node_noise},
                               {"node_jitter_px", m_train.augment.node_jitter},
                               {"node_drop", m_train.augment.node_drop},
                               {"node_spurious", m_train.augment.node_spurious},
                               {"spurious_px", {m_train.augment.spurious_min, m_train.augment.spurious_max}}}},
                             {"threads", m_threads},
                             {"scales", scales},
                             {"seconds", total_s}}},
                           {"tool", std::string("sam-train-export ") + cli::version()}};
    if (!vmaps.empty()) {
        auto bytes = nn::serialize_model(card, *model);
        auto loaded = edges::load_edge_model_bytes(bytes, "validation");
        nlohmann::json per_scale = nlohmann::json::array();
        auto counts_json = [](const edges::EdgeValidation& v) {
            return nlohmann::json{{"B", {{"precision", v.edges.precision()}, {"recall", v.edges.recall()},
                                         {"tp", v.edges.tp}, {"predicted", v.edges.predicted}, {"annotated", v.edges.annotated}}},
                                  {"C", {{"precision", v.behaviours.precision()}, {"recall", v.behaviours.recall()},
                                         {"tp", v.behaviours.tp}}},
                                  {"seconds", v.seconds}};
        };
        for (std::size_t i = 0; i < nets.size() && nets.size() > 1; ++i) {
            edges::PredictOptions po;
            po.only_scales = {static_cast<int>(i)};
            auto v = edges::validate_edge_model(loaded, vmaps, po);
            auto j = counts_json(v);
            j["window"] = m_windows[i];
            per_scale.push_back(j);
        }
        auto v = edges::validate_edge_model(loaded, vmaps);
        card["validation"] = counts_json(v);
        card["validation"]["maps"] = vnames;
        card["validation"]["protocol"] = "paper (B)/(C): edges predicted on the annotated nodes";
        if (!per_scale.empty()) card["validation"]["single_scale"] = per_scale;
        std::ostringstream msg;
        msg << "validation on " << vmaps.size() << " maps: (B) P " << v.edges.precision() << " R " << v.edges.recall()
            << ", (C) P " << v.behaviours.precision() << " R " << v.behaviours.recall();
        cli::log(0, msg.str());
        for (const auto& s : per_scale) cli::log(0, "  single scale: " + s.dump());
    }
    io::set_model_provenance(
        card, m_provenance.make("Research: predicting the edges and behaviours of " + m_type +
                                    " maps like its training data, as sam-read's edge stage (--type " + m_type + ")",
                                map_training_data(m_type, m_data, m_exclude, names.get<std::vector<std::string>>(), m_val,
                                                  vnames.get<std::vector<std::string>>())));
    nn::write_model_file(m_output, card, *model, m_overwrite);
    return cli::exit_ok;
}

}  // namespace sam::train_export
