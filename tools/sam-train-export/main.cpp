// sam-train-export: trains a network and writes its model file (weights + JSON card).
//   sam-train-export node --type sketch --data DIR_OR_MANIFEST [--val ...] -o model.pt
//   sam-train-export edge --type sketch --data DIR_OR_MANIFEST [--val-maps NAME ...] -o edge.model
//   sam-train-export tune node.pt --val DIR_OR_MANIFEST [--views 8] -o retuned.pt
// Exit codes: 0 ok, 1 runtime/data error, 2 usage error.
#include <cstdio>
#include <iostream>
#include <sstream>

#include "edge_command.hpp"
#include "gln_command.hpp"
#include "road_command.hpp"
#include "provenance.hpp"
#include "sam/cli/runner.hpp"
#include "sam/cli/tool_examples.hpp"
#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/nn/runtime.hpp"
#include "sam/train/node_trainer.hpp"

// LibTorch allocates and frees large blocks every step; jemalloc keeping freed pages makes
// training 4-10x faster here.
extern "C" {
const char* malloc_conf = "dirty_decay_ms:-1,muzzy_decay_ms:-1";
}

namespace {

// Validates (and with tune, tunes beta_cp and the cluster radius) on vmaps, records it in the card.
void validate(sam::nodes::NodeModel& model, const std::vector<sam::train::TrainingMap>& vmaps, bool tune) {
    using namespace sam;
    auto v = train::validate_node_model(model, vmaps, tune);
    model.card["validation"] = {{"maps", v.maps}, {"threshold", v.threshold}, {"cluster_radius", v.cluster_radius}, {"tuned", tune}, {"predicted", v.counts.predicted},
                                {"annotated", v.counts.annotated}, {"matched", v.counts.matched},
                                {"precision", v.counts.precision()}, {"recall", v.counts.recall()},
                                {"match_radius", model.params.match_radius}, {"views", model.params.views},
                                {"matching", "greedy one-to-one on distance"}};
    std::ostringstream msg;
    msg << "validation on " << v.maps.size() << " maps (" << model.params.views << " views): threshold " << v.threshold
        << " cluster radius " << v.cluster_radius << " precision " << v.counts.precision() << " recall "
        << v.counts.recall() << " (" << v.counts.matched << "/" << v.counts.predicted << " predicted, "
        << v.counts.annotated << " annotated)";
    cli::log(0, msg.str());
}

struct NodeCommand {
    std::string type = "sketch";
    std::vector<std::string> data;
    std::vector<std::string> val;
    std::vector<std::string> exclude;
    std::vector<std::string> val_names;
    std::string output;
    bool overwrite = false;
    bool no_pretrain = false;
    bool tune = true;
    sam::train::NodeTrainOptions train;
    double width = 0.5;
    double scale = 0;  // 0 = the map type's default
    int patch = 41;
    int views = 1;
    sam::train_export::ProvenanceOptions provenance;

    void setup(CLI::App& app) {
        app.add_option("--type", type, "Map type: sketch, floorplan or satellite")->check(CLI::IsMember({"sketch", "floorplan", "satellite"}));
        app.add_option("--data", data, "Training maps: reference-layout directory or .csv/.json manifest (repeatable)")->required();
        app.add_option("--val", val, "Validation maps (same forms); metrics and threshold go into the card");
        app.add_option("--val-maps", val_names, "Names of --data maps to hold out for validation instead");
        app.add_option("--exclude", exclude, "Names of maps to leave out of --data");
        app.add_option("-o,--output", output, "Model file to write")->required();
        app.add_flag("--overwrite", overwrite, "Replace an existing output file");
        app.add_flag("--no-pretrain", no_pretrain, "Skip SupCon pre-training (fine-tune from scratch)");
        app.add_option("--pretrain-steps", train.pretrain_steps, "SupCon steps")->capture_default_str();
        app.add_option("--finetune-steps", train.finetune_steps, "Classification steps")->capture_default_str();
        app.add_option("--batch", train.batch, "Batch size")->capture_default_str();
        app.add_option("--pretrain-lr", train.pretrain_lr, "SupCon learning rate (Adam)")->capture_default_str();
        app.add_option("--finetune-lr", train.finetune_lr, "Fine-tuning learning rate (Adam)")->capture_default_str();
        app.add_option("--width", width, "MobileNetV2 width multiplier")->capture_default_str();
        app.add_option("--scale", scale, "Input scale (map resized before patches are taken; default 1/3)")->capture_default_str();
        app.add_option("--patch", patch, "Patch size in scaled pixels (odd)")->capture_default_str();
        app.add_option("--positives", train.sampler.positives_per_changepoint, "Positives per changepoint")->capture_default_str();
        app.add_option("--route-negatives", train.sampler.route_fraction,
                       "Fraction of negatives drawn on the annotated routes (edges), away from changepoints")
            ->check(CLI::Range(0.0, 0.7))->capture_default_str();
        app.add_option("--seed", train.seed, "Random seed")->capture_default_str();
        sam::cli::add_threads_option(app, train.threads, "Forward passes run side by side in validation (speed, never the result: each operation runs on one thread)");
        app.add_option("--checkpoint", train.checkpoint, "Checkpoint file, written every --checkpoint-every steps");
        app.add_option("--checkpoint-every", train.checkpoint_every, "Steps between checkpoints")->capture_default_str();
        app.add_flag("--resume", train.resume, "Continue from --checkpoint when it exists");
        app.add_flag("!--no-tune", tune, "Keep the default threshold instead of tuning it on --val");
        app.add_option("--views", views, "Dihedral test-time views the model scores with (1, 2, 4 or 8; stored in the card)")
            ->check(CLI::IsMember({1, 2, 4, 8}))->capture_default_str();
        provenance.setup(app);
    }

    int run() {
        using namespace sam;
        cli::require_new_output(output, overwrite);
        provenance.resolve_date();  // a bad --date fails before training
        if (patch < 3 || patch % 2 == 0) throw UsageError("--patch must be odd and >= 3");
        if (!val_names.empty() && !val.empty()) throw UsageError("give --val or --val-maps, not both");
        std::vector<train::TrainingMap> maps = train::load_maps(data), vmaps;
        if (!exclude.empty()) maps = train::select_maps(std::move(maps), exclude, false);
        if (!val_names.empty()) {
            vmaps = train::select_maps(maps, val_names, true);
            maps = train::select_maps(std::move(maps), val_names, false);
        }
        for (auto& m : train::load_maps(val)) vmaps.push_back(std::move(m));
        if (maps.empty()) throw UsageError("no training maps left");

        train.params = nodes::NodeModelParams::defaults_for(type);
        if (scale > 0) train.params.input_scale = scale;
        train.params.views = views;
        train.net.patch_size = patch;
        train.net.encoder.width_mult(width);
        train.pretrain = !no_pretrain;
        std::string names;
        for (const auto& m : maps) names += " " + m.name;
        cli::log(0, "training a " + type + " node model on " + std::to_string(maps.size()) + " maps:" + names);
        const bool tty = cli::stderr_is_tty();
        train.progress = [&](const train::TrainProgress& p) {
            if (!tty && p.step != p.steps && p.step % 50 != 0) return;
            char line[160];
            std::snprintf(line, sizeof line, "%s %d/%d loss %.4f elapsed %.0fs eta %.0fs", p.phase.c_str(), p.step,
                          p.steps, p.loss, p.elapsed_s, p.eta_s);
            if (tty) std::cerr << "\r" << line << "\033[K" << (p.step == p.steps ? "\n" : "") << std::flush;
            else cli::log(0, line);
        };
        nodes::NodeModel model = train::train_node_model(maps, train);
        cli::log(0, "trained in " + std::to_string(model.card["training"]["seconds"].get<double>()) + " s");
        if (!vmaps.empty()) validate(model, vmaps, tune);
        model.card["tool"] = std::string("sam-train-export ") + cli::version();
        std::vector<std::string> map_names, val_map_names;
        for (const auto& m : maps) map_names.push_back(m.name);
        for (const auto& m : vmaps) val_map_names.push_back(m.name);
        io::set_model_provenance(
            model.card, provenance.make("Research: scoring the changepoints of " + type +
                                            " maps like its training data, as sam-read's node stage (--type " + type + ")",
                                        train_export::map_training_data(type, data, exclude, map_names, val, val_map_names)));
        model.save(output, overwrite);
        return cli::exit_ok;
    }
};

// Re-validates a trained node model on other maps, or with another number of test-time views,
// and writes it with the threshold and cluster radius tuned there (the weights are unchanged).
struct TuneCommand {
    std::string model_path;
    std::vector<std::string> val;
    std::vector<std::string> val_names;
    std::string output;
    bool overwrite = false;
    int views = 0;
    int threads = 1;  // cli::add_threads_option sets the default
    bool tune = true;
    double threshold = -1, cluster_radius = -1;
    std::string chosen_by;

    void setup(CLI::App& app) {
        app.add_option("model", model_path, "Node model file to re-tune")->required();
        app.add_option("--threshold", threshold, "Set beta_cp instead of tuning it (then only validated; e.g. chosen for the whole read)")
            ->check(CLI::Range(0.0, 1.0));
        app.add_option("--cluster-radius", cluster_radius, "Set the cluster radius (native px) instead of tuning it")
            ->check(CLI::Range(0.5, 1000.0));
        app.add_option("--chosen-by", chosen_by, "With --threshold/--cluster-radius: how they were chosen (recorded in the card)");
        app.add_option("--val", val, "Maps to tune on: reference-layout directory or .csv/.json manifest (repeatable)")->required();
        app.add_option("--val-maps", val_names, "Only these maps of --val");
        app.add_option("-o,--output", output, "Model file to write")->required();
        app.add_flag("--overwrite", overwrite, "Replace an existing output file");
        app.add_option("--views", views, "Dihedral test-time views (1, 2, 4 or 8; default: the model's)")
            ->check(CLI::IsMember({1, 2, 4, 8}));
        sam::cli::add_threads_option(app, threads, "Forward passes run side by side (speed, never the result: each operation runs on one thread)");
        app.add_flag("!--no-tune", tune, "Only validate at the model's threshold and radius (recorded in the card)");
    }

    int run() {
        using namespace sam;
        cli::require_new_output(output, overwrite);
        nn::set_threads(threads);
        nodes::NodeModel model = nodes::NodeModel::load(model_path);
        auto vmaps = train::load_maps(val);
        if (!val_names.empty()) vmaps = train::select_maps(std::move(vmaps), val_names, true);
        if (vmaps.empty()) throw UsageError("no maps to tune on");
        if (views > 0) model.params.views = views;
        if (model.card.contains("validation")) model.card["previous_validation"] = model.card["validation"];
        const bool given = threshold >= 0 || cluster_radius >= 0;
        if (!given && !chosen_by.empty()) throw UsageError("--chosen-by goes with --threshold or --cluster-radius");
        if (given) {
            // Values chosen by another criterion than the node F1 tune optimises (for instance the
            // whole read's edge F1): set, recorded with how they were chosen, and only validated.
            if (threshold >= 0) model.params.threshold = threshold;
            if (cluster_radius >= 0) model.params.cluster_radius = cluster_radius;
            model.card["parameters_chosen"] = {{"threshold", model.params.threshold},
                                               {"cluster_radius", model.params.cluster_radius},
                                               {"by", chosen_by.empty() ? std::string("given to sam-train-export tune") : chosen_by}};
        }
        validate(model, vmaps, tune && !given);
        model.card["tool"] = std::string("sam-train-export tune ") + cli::version();
        model.save(output, overwrite);
        return cli::exit_ok;
    }
};

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Trains a sam network and writes its model file (weights + JSON card).\n"
                 "Exit codes: 0 ok, 1 runtime/data error, 2 usage error.",
                 "sam-train-export"};
    sam::cli::CommonOptions common;
    sam::cli::add_common_options(app, common);
    app.require_subcommand(1, 1);
    NodeCommand node;
    auto* node_app = app.add_subcommand("node", "Train phi_node (changepoint scorer)");
    node.setup(*node_app);
    sam::train_export::EdgeCommand edge;
    auto* edge_app = app.add_subcommand("edge", "Train phi_edge (multi-scale edge predictor with Sinkhorn)");
    edge.setup(*edge_app);
    TuneCommand tune;
    auto* tune_app = app.add_subcommand("tune", "Re-tune a node model's threshold and cluster radius on maps (weights kept)");
    tune.setup(*tune_app);
    sam::train_export::GlnCommand gln;
    auto* gln_app = app.add_subcommand("gln", "Train the GLN of the SAM Localisation System on simulated trajectories");
    gln.setup(*gln_app);
    sam::train_export::RoadCommand road;
    auto* road_app = app.add_subcommand("road", "Train phi_road (per-pixel road probability: satellite roads, floor-plan corridors, sketch streets)");
    road.setup(*road_app);
    sam::cli::examples::add_footers(app);  // docs/man/sam-train-export.md, EXAMPLES
    return sam::cli::run(app, argc, argv, [&] {
        if (gln_app->parsed()) {
            sam::cli::set_log_options(common, "sam-train-export gln");
            return gln.run();
        }
        if (road_app->parsed()) {
            sam::cli::set_log_options(common, "sam-train-export road");
            return road.run();
        }
        if (tune_app->parsed()) {
            sam::cli::set_log_options(common, "sam-train-export tune");
            return tune.run();
        }
        if (edge_app->parsed()) {
            sam::cli::set_log_options(common, "sam-train-export edge");
            return edge.run();
        }
        (void)node_app;
        sam::cli::set_log_options(common, "sam-train-export node");
        return node.run();
    });
}
