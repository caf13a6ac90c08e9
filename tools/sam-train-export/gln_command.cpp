#include "gln_command.hpp"

#include <chrono>
#include <sstream>

#include "sam/cli/runner.hpp"
#include "sam/error.hpp"
#include "sam/sim/navigation.hpp"

namespace sam::train_export {

void GlnCommand::setup(CLI::App& app) {
    app.description(
        "Train the GLN of the SAM Localisation System on simulated trajectories: the oracle drives random\n"
        "routes (easy, medium, hard) through generated training worlds (floor-plan annotations, depth from\n"
        "3 simulated cameras); every --stride-th frame becomes a sample (last --frames frames, the SAM crop\n"
        "around the true edge, its proximity label). Variants: sls (crops on the true edge), sls-aug (crops\n"
        "re-centred on a neighbouring edge and one edge's behaviour changed at random), gln-heu (GraphNav's\n"
        "baseline: no proximity head).");
    app.add_option("--variant", m_variant, "sls, sls-aug or gln-heu")
        ->check(CLI::IsMember({"sls", "sls-aug", "gln-heu"}))
        ->capture_default_str();
    app.add_option("--seed", m_seed0, "First training world seed (training split: 0-99999)")->capture_default_str();
    app.add_option("--worlds", m_worlds, "Training worlds")->check(CLI::Range(1, 100000))->capture_default_str();
    app.add_option("--val-seed", m_val_seed0, "First validation world seed (validation split: 100000-100999)")
        ->capture_default_str();
    app.add_option("--val-worlds", m_val_worlds, "Validation worlds (0 = none)")->check(CLI::Range(0, 1000))->capture_default_str();
    app.add_option("--routes", m_collect.routes_per_difficulty, "Routes of each difficulty per world")
        ->check(CLI::Range(1, 100))
        ->capture_default_str();
    app.add_option("--stride", m_collect.stride, "Keep every N-th frame as a sample")->check(CLI::Range(1, 100))->capture_default_str();
    app.add_option("--frames", m_train.frames, "Frames of history per sample (the GLN's T)")->check(CLI::Range(1, 64))->capture_default_str();
    app.add_option("--feature", m_train.feature, "Image feature width")->check(CLI::Range(4, 1024))->capture_default_str();
    app.add_option("--hidden", m_train.hidden, "Graph MLP width")->check(CLI::Range(4, 1024))->capture_default_str();
    app.add_option("--blocks", m_train.blocks, "Graph-network blocks")->check(CLI::Range(1, 8))->capture_default_str();
    app.add_option("--lambda", m_train.lambda, "Weight of the proximity loss")->check(CLI::NonNegativeNumber)->capture_default_str();
    app.add_option("--epochs", m_train.epochs, "Epochs")->check(CLI::Range(1, 1000))->capture_default_str();
    app.add_option("--batch", m_train.batch, "Samples per batch")->check(CLI::Range(1, 4096))->capture_default_str();
    app.add_option("--lr", m_train.lr, "Learning rate (Adam, cosine decay)")->check(CLI::PositiveNumber)->capture_default_str();
    app.add_option("--train-seed", m_train.seed, "Seed of initialisation and shuffling")->capture_default_str();
    cli::add_threads_option(app, m_train.threads, "Threads (the GLN trainer runs each operation on one thread: the weights never depend on it)");
    app.add_option("--time-limit", m_train.time_limit_s, "Stop after the epoch that passes this many seconds (0 = none)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    app.add_option("-o,--output", m_output, "Model file to write")->required();
    app.add_flag("--overwrite", m_overwrite, "Replace an existing output file");
    m_provenance.setup(app);
}

namespace {

std::vector<nav::GlnSample> collect(std::uint64_t seed0, int worlds, const sim::CollectOptions& options,
                                    sim::CollectStats& stats, const char* what) {
    std::vector<nav::GlnSample> all;
    for (int i = 0; i < worlds; ++i) {
        const std::uint64_t seed = seed0 + static_cast<std::uint64_t>(i);
        const auto wc = sim::make_world_case(seed, false);
        auto s = sim::collect_gln_samples(wc, options, seed, &stats);
        all.insert(all.end(), std::make_move_iterator(s.begin()), std::make_move_iterator(s.end()));
        cli::log(1, std::string(what) + " world " + std::to_string(seed) + ": " + std::to_string(all.size()) + " samples");
    }
    return all;
}

}  // namespace

int GlnCommand::run() {
    cli::require_new_output(m_output, m_overwrite);
    m_provenance.resolve_date();  // a bad --date fails before training
    if (m_seed0 + static_cast<std::uint64_t>(m_worlds) > 100000)
        throw UsageError("training worlds must stay in the training split (seeds 0-99999)");
    if (m_val_worlds > 0 && (m_val_seed0 < 100000 || m_val_seed0 + static_cast<std::uint64_t>(m_val_worlds) > 101000))
        throw UsageError("validation worlds must stay in the validation split (seeds 100000-100999)");
    const bool aug = m_variant == "sls-aug";
    m_train.proximity = m_variant != "gln-heu";
    m_train.behaviour_noise_p = aug ? 0.5 : 0.0;
    m_collect.frames = m_train.frames;
    sim::CollectOptions train_collect = m_collect;
    train_collect.recentre_p = aug ? 0.3 : 0.0;
    if (const auto why = m_train.invalid(); !why.empty()) throw UsageError(why);

    const auto t0 = std::chrono::steady_clock::now();
    sim::CollectStats train_stats, val_stats;
    const auto train = collect(m_seed0, m_worlds, train_collect, train_stats, "training");
    const auto val = collect(m_val_seed0, m_val_worlds, m_collect, val_stats, "validation");
    const double collect_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cli::log(0, "collected " + std::to_string(train.size()) + " training samples (" + std::to_string(train_stats.episodes) +
                    " oracle episodes, " + std::to_string(train_stats.near) + " near a changepoint) and " +
                    std::to_string(val.size()) + " validation samples in " + std::to_string(static_cast<int>(collect_s)) + " s");
    if (train.empty()) throw Error("no training samples: the worlds gave no routes");

    m_train.card_extra["variant"] = m_variant;
    m_train.card_extra["training_data"] = {
        {"worlds", "generated indoor worlds, floor-plan annotations, seeds " + std::to_string(m_seed0) + "-" +
                       std::to_string(m_seed0 + static_cast<std::uint64_t>(m_worlds) - 1)},
        {"routes_per_difficulty", m_collect.routes_per_difficulty},
        {"episodes", train_stats.episodes},
        {"oracle_successes", train_stats.oracle_successes},
        {"samples", train.size()},
        {"near_samples", train_stats.near},
        {"recentred_crops", train_stats.recentred},
        {"stride", m_collect.stride},
        {"crop", {{"successor_hops", m_collect.crop.successor_hops}, {"predecessor_hops", m_collect.crop.predecessor_hops}}},
        {"near_distance_m", m_collect.episode.near_distance},
        {"behaviour_noise_p", m_train.behaviour_noise_p},
        {"recentre_p", train_collect.recentre_p}};
    if (m_val_worlds > 0)
        m_train.card_extra["validation_data"] = {
            {"worlds", "seeds " + std::to_string(m_val_seed0) + "-" +
                           std::to_string(m_val_seed0 + static_cast<std::uint64_t>(m_val_worlds) - 1)},
            {"samples", val.size()}};
    {
        auto data = m_train.card_extra["training_data"];
        data["description"] = "oracle trajectories through " + data["worlds"].get<std::string>() + ", " +
                              std::to_string(m_collect.routes_per_difficulty) + " routes of each difficulty per world";
        io::set_model_provenance(
            m_train.card_extra,
            m_provenance.make("Research: localising a robot on the edges of a SAM in sam-nav run and sim, from depth "
                              "like the simulator's (3 cameras, 140 degrees, 0.3-3.5 m)",
                              std::move(data)));
    }
    const auto report = train::train_gln(train, val, m_train, m_output, m_overwrite, [](const std::string& line) {
        cli::log(0, line);
    });
    const auto last = report.last();
    std::ostringstream s;
    s << "wrote " << m_output << ": " << report.epochs.size() << " epochs in " << static_cast<int>(report.seconds)
      << " s; validation edge accuracy " << last.val_edge_accuracy << ", proximity accuracy " << last.val_near_accuracy;
    cli::log(0, s.str());
    return cli::exit_ok;
}

}  // namespace sam::train_export
