// sam-nav sim: episodes in the navigation simulator (docs/sim.md): routes of one difficulty on
// generated worlds, driven with a SAM (annotated or predicted) and a localiser; prints SR and PC,
// -HL (controller failures forgiven) and -Nav (every failure counts).
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "pipe_navigator.hpp"
#include "sam/cli/runner.hpp"
#include "sam/error.hpp"
#include "sam/io/graphml.hpp"
#include "sam/sim/navigation.hpp"
#include "sam/sim/picture.hpp"
#include "sam/synth/dataset.hpp"

namespace sam::navtool {

namespace {

struct SimArgs {
    std::uint64_t seed = 200000;
    int episodes = 20;
    int routes_per_world = 1;
    std::string difficulty = "easy";
    std::string sam = "annotated";
    std::string predicted;
    std::string localiser = "sls-aug";
    std::string model;
    std::string pictures;
    bool json = false;
    bool pipe = false;
    double near_threshold = 0.5;
    double lost_confidence = nav::NavigatorOptions{}.lost_confidence;
};

std::string model_for(const SimArgs& a) {
    if (!a.model.empty()) return a.model;
    if (a.localiser == "sls") return bundled_model("gln_sls.gln");
    if (a.localiser == "gln-heu") return bundled_model("gln_heu.gln");
    return bundled_model("gln_sls_aug.gln");
}

int run_sim(const SimArgs& a, const std::string& self) {
    const auto difficulty = sim::parse_difficulty(a.difficulty);
    const auto source = sim::parse_sam_source(a.sam);
    const auto localiser = sim::parse_localiser(a.localiser);
    if (!a.predicted.empty() && source == sim::SamSource::annotated)
        throw UsageError("--predicted goes with --sam floorplan or --sam sketch");
    if (a.pipe && localiser == sim::Localiser::oracle) throw UsageError("--pipe drives sam-nav run: not with the oracle");
    if (!a.pictures.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(a.pictures, ec);
        if (ec) throw IoError(a.pictures + ": cannot create the folder: " + ec.message());
        if (::access(a.pictures.c_str(), W_OK | X_OK) != 0) throw IoError(a.pictures + ": cannot write: the folder is not writable");
    }

    std::unique_ptr<nav::GlnScorer> scorer;
    std::string model;
    if (localiser != sim::Localiser::oracle) {
        model = model_for(a);
        scorer = std::make_unique<nav::GlnScorer>(nav::Gln::load(model));
        if (localiser != sim::Localiser::gln_heu && !scorer->has_proximity())
            throw UsageError(model + " has no changepoint-proximity head: use --localiser gln-heu");
    }
    nav::NavigatorOptions no;
    no.near_threshold = a.near_threshold;
    no.lost_confidence = a.lost_confidence;
    const sim::EpisodeOptions eo;

    sim::NavSummary summary;
    nlohmann::ordered_json episodes = nlohmann::json::array();
    const int max_worlds = 4 * a.episodes + 10;
    std::uint64_t seed = a.seed;
    for (int w = 0; w < max_worlds && summary.episodes < a.episodes; ++w, ++seed) {
        sim::WorldCase wc;
        try {
            wc = sim::make_world_case(seed);
        } catch (const Error& e) {
            // A generator bug on one seed (issue: some seeds fail) must not stop the evaluation.
            cli::log(0, "world " + std::to_string(seed) + " skipped: " + e.what());
            continue;
        }
        const auto routes = sim::table_routes(wc, difficulty, a.routes_per_world, seed);
        if (routes.empty()) continue;
        Sam nav_sam;
        const Sam* nav = &wc.truth;
        if (source != sim::SamSource::annotated) {
            if (a.predicted.empty()) {
                nav = source == sim::SamSource::sketch ? &wc.sketch : &wc.truth;
            } else {
                const auto type = source == sim::SamSource::sketch ? synth::MapType::sketch : synth::MapType::floorplan;
                const auto path = std::filesystem::path(a.predicted) / (synth::map_stem(type, seed) + ".graphml");
                if (!std::filesystem::exists(path))
                    throw Error(path.string() + ": no predicted SAM for world " + std::to_string(seed) +
                                " (make it with sam-synth and sam-read; eval/table2.sh does)");
                nav_sam = io::read_graphml(path.string());
                nav = &nav_sam;
            }
        }
        for (std::size_t r = 0; r < routes.size() && summary.episodes < a.episodes; ++r) {
            const auto& route = routes[r];
            sim::Trace trace;
            const std::uint64_t ep_seed = seed * 1000 + r;
            sim::ExternalNavigator external;
            std::unique_ptr<PipeNavigator> piped;
            if (a.pipe) {
                external = [&](const Sam& s, EdgeId start, const std::vector<NodeId>& goals) {
                    piped = std::make_unique<PipeNavigator>(self, s, start, goals, model, a.localiser, a.near_threshold);
                    return piped->policy();
                };
            }
            const auto run = sim::run_navigation(wc, route, source, *nav, localiser, scorer.get(), no, eo, ep_seed,
                                                 a.pictures.empty() ? nullptr : &trace, external);
            summary.add(run);
            const auto& res = run.result;
            std::ostringstream line;
            line << "world " << seed << " route " << r << " (" << route.changepoints() << " changepoints"
                 << (route.circuit ? ", circuit" : "") << "): " << (res.success_nav ? "success" : res.success_hl ? "success-HL" : "failed")
                 << ", PC-HL " << std::fixed << std::setprecision(2) << res.pc_hl << ", PC-Nav " << res.pc_nav;
            if (!run.setup_error.empty()) line << " [" << run.setup_error << "]";
            else if (!res.first_failure_reason.empty()) line << " [" << res.first_failure_reason << "]";
            cli::log(1, line.str());
            nlohmann::ordered_json e;
            e["world"] = seed;
            e["route"] = r;
            e["changepoints"] = route.changepoints();
            e["circuit"] = route.circuit;
            e["success_hl"] = res.success_hl;
            e["success_nav"] = res.success_nav;
            e["pc_hl"] = res.pc_hl;
            e["pc_nav"] = res.pc_nav;
            e["failure"] = run.setup_error.empty() ? sim::to_string(res.first_failure) : "sam";
            e["reason"] = run.setup_error.empty() ? res.first_failure_reason : run.setup_error;
            e["sim_time"] = res.sim_time;
            episodes.push_back(e);
            if (!a.pictures.empty()) {
                const auto png = std::filesystem::path(a.pictures) /
                                 ("world" + std::to_string(seed) + "_route" + std::to_string(r) + ".png");
                sim::write_episode_picture(png.string(), wc.world, wc.truth, route, &trace);
            }
        }
    }
    if (summary.episodes < a.episodes)
        cli::log(0, "only " + std::to_string(summary.episodes) + " " + a.difficulty + " routes in " +
                        std::to_string(max_worlds) + " worlds from seed " + std::to_string(a.seed));
    summary.finish();
    if (a.json) {
        nlohmann::ordered_json j;
        j["difficulty"] = a.difficulty;
        j["sam"] = a.sam;
        j["predicted"] = !a.predicted.empty();
        j["localiser"] = a.localiser;
        j["model"] = model.empty() ? nlohmann::json(nullptr) : nlohmann::json(std::filesystem::path(model).filename().string());
        j["first_seed"] = a.seed;
        j["episodes"] = summary.episodes;
        j["sr_hl"] = summary.sr_hl;
        j["pc_hl"] = summary.pc_hl;
        j["sr_nav"] = summary.sr_nav;
        j["pc_nav"] = summary.pc_nav;
        j["behaviour_failures"] = summary.behaviour_failures;
        j["controller_failures"] = summary.controller_failures;
        j["sam_failures"] = summary.setup_failures;
        j["runs"] = episodes;
        std::cout << j.dump(2) << '\n';
    } else {
        std::cout << std::fixed << std::setprecision(1) << a.difficulty << " routes, " << a.sam
                  << (a.predicted.empty() ? "" : " (predicted)") << " SAM, " << a.localiser << ": " << summary.episodes
                  << " episodes\n"
                  << "SR-HL " << 100 * summary.sr_hl << "  PC-HL " << 100 * summary.pc_hl << "  SR-Nav "
                  << 100 * summary.sr_nav << "  PC-Nav " << 100 * summary.pc_nav << '\n';
    }
    std::cout << std::flush;
    return cli::exit_ok;
}

}  // namespace

Body setup_sim(CLI::App& app) {
    auto a = std::make_shared<SimArgs>();
    app.description(
        "Episodes in the navigation simulator on generated indoor worlds (seed after seed from --seed; the\n"
        "test split is 200000-200999): routes of --difficulty (easy 2-3 changepoints, medium 4-5, hard\n"
        "6-10, a circuit where the world has a loop), driven with a SAM and a localiser. Prints SR and PC,\n"
        "-HL (controller failures forgiven, as an operator would correct them) and -Nav (every failure counts).");
    app.add_option("--seed", a->seed, "First world seed")->capture_default_str();
    app.add_option("--episodes", a->episodes, "Episodes (routes)")->check(CLI::Range(1, 100000))->capture_default_str();
    app.add_option("--routes-per-world", a->routes_per_world, "Routes per world")->check(CLI::Range(1, 100))->capture_default_str();
    app.add_option("--difficulty", a->difficulty, "easy, medium or hard")
        ->check(CLI::IsMember({"easy", "medium", "hard"}))
        ->capture_default_str();
    app.add_option("--sam", a->sam,
                   "The SAM the robot navigates with: annotated (the world's floor-plan annotation), floorplan or "
                   "sketch (that rendering's SAM: predicted with --predicted, else its annotation)")
        ->check(CLI::IsMember({"annotated", "floorplan", "sketch"}))
        ->capture_default_str();
    app.add_option("--predicted", a->predicted,
                   "Folder of predicted SAMs named like sam-synth's maps (floorplan_200000.graphml ...)");
    app.add_option("--localiser", a->localiser, "sls, sls-aug, gln-heu or oracle (ground-truth localisation)")
        ->check(CLI::IsMember({"sls", "sls-aug", "gln-heu", "oracle"}))
        ->capture_default_str();
    app.add_option("--model", a->model, "GLN model file (default: the bundled one of --localiser)");
    app.add_option("--near-threshold", a->near_threshold, "Changepoint detector threshold")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    app.add_option("--lost-confidence", a->lost_confidence,
                   "Edge-pose probability below which (for a while) the navigator stops as lost; 0 = never")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    app.add_option("--pictures", a->pictures, "Write a picture of every episode (route, true path, failures) here");
    app.add_flag("--pipe", a->pipe, "Drive `sam-nav run` through pipes (binary frames in, status lines out) instead of in-process");
    app.add_flag("--json", a->json, "JSON: {episodes, sr_nav, pc_nav, sr_hl, pc_hl, ..., runs: [...]}");
    return [a] {
        std::error_code ec;
        const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
        return run_sim(*a, ec ? std::string("sam-nav") : self.string());
    };
}

}  // namespace sam::navtool
