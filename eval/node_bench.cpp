// sam-node-bench: Task (A) precision/recall of a node model on annotated maps, node-stage
// time, and (with --baseline) the same run with per-patch scoring (the reference algorithm),
// so that one run shows the speed ratio and whether both give the same nodes.
//   sam-node-bench --model m.pt --data ../shared/data/reference/hand_drawn --maps COM2_L3 [--baseline]
#include <chrono>
#include <cstdio>
#include <iostream>

#include "sam/cli/runner.hpp"
#include "sam/nn/runtime.hpp"
#include "sam/nodes/predict.hpp"
#include "sam/train/node_trainer.hpp"

extern "C" {
const char* malloc_conf = "dirty_decay_ms:-1,muzzy_decay_ms:-1";
}

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Node prediction benchmark: P/R (greedy one-to-one matching), time, dense vs per-patch.", "sam-node-bench"};
    std::string model_path;
    std::vector<std::string> data, names;
    bool baseline = false;
    int threads = 2, repeats = 3;
    double threshold = -1, radius = -1;
    app.add_option("--model", model_path, "Node model")->required();
    app.add_option("--data", data, "Annotated maps (directory or manifest)")->required();
    app.add_option("--maps", names, "Only these map names");
    app.add_flag("--baseline", baseline, "Also score every grid point with its own patch");
    app.add_option("--threads", threads, "LibTorch threads")->capture_default_str();
    app.add_option("--repeats", repeats, "Timed repeats of the dense node stage (best is reported)")->capture_default_str();
    app.add_option("--threshold", threshold, "Override beta_cp");
    app.add_option("--cluster-radius", radius, "Override cluster radius");
    int refine = 2;
    app.add_option("--refine", refine, "Dense shift-and-stitch passes per axis")->capture_default_str();
    int views = 0;
    app.add_option("--views", views, "Dense dihedral test-time views (0 = the model's)")->capture_default_str();
    return sam::cli::run(app, argc, argv, [&] {
        sam::nn::set_threads(threads);
        auto model = sam::nodes::NodeModel::load(model_path);
        auto maps = sam::train::load_maps(data);
        if (!names.empty()) maps = sam::train::select_maps(std::move(maps), names, true);
        sam::nodes::NodeOptions o;
        o.threshold = threshold;
        o.cluster_radius = radius;
        o.refine = refine;
        o.views = views;
        const double match = model.params.match_radius;
        std::printf("model %s: %s, threshold %.3g, grid %.3g px, match radius %.3g px, %d threads, refine %d, views %d\n", model_path.c_str(),
                    model.params.map_type.c_str(), threshold >= 0 ? threshold : model.params.threshold,
                    model.params.grid_step, match, threads, refine, views > 0 ? views : model.params.views);
        std::printf("%-18s %9s %6s %5s %5s %5s %9s", "map", "size", "dense_s", "pred", "gt", "match", "P / R");
        if (baseline)
            std::printf(" %9s %5s %5s %8s %8s %s %8s %s", "patch_s", "pred", "match", "ratio", "max|ds|", "same_nodes",
                        "exact_s", "exact=patch");
        std::printf("\n");
        sam::train::MatchCounts total_d, total_p;
        double td = 0, tp = 0, te_total = 0;
        std::size_t exact_identical = 0, exact_count = 0;
        // The changepoints of one map in one scoring mode, with the score grid they came from
        // and the seconds it took.
        struct Run {
            std::vector<sam::nodes::ScoredPoint> nodes;
            sam::nodes::ScoreGrid grid;
            double seconds = 0;
        };
        auto run = [&](const cv::Mat& image, sam::nodes::ScoringMode mode) {
            auto mo = o;
            mo.mode = mode;
            Run r;
            const auto t0 = Clock::now();
            r.nodes = sam::nodes::predict_changepoints(image, model, mo, &r.grid);
            r.seconds = since(t0);
            return r;
        };
        auto points = [](const std::vector<sam::nodes::ScoredPoint>& nodes) {
            std::vector<cv::Point2d> out;
            for (const auto& p : nodes) out.emplace_back(p.x, p.y);
            return out;
        };
        for (auto& m : maps) {
            Run dense = run(m.image, sam::nodes::ScoringMode::dense);
            for (int r = 1; r < repeats; ++r) {
                Run again = run(m.image, sam::nodes::ScoringMode::dense);
                if (again.seconds < dense.seconds) dense = std::move(again);
            }
            const double best = dense.seconds;
            const auto dp = points(dense.nodes);
            auto cd = sam::train::match_greedy(dp, m.changepoints, match);
            total_d += cd;
            td += best;
            char size[32];
            std::snprintf(size, sizeof size, "%dx%d", m.image.cols, m.image.rows);
            std::printf("%-18s %9s %6.3f %5d %5d %5d %4.2f/%4.2f", m.name.c_str(), size, best, cd.predicted, cd.annotated,
                        cd.matched, cd.precision(), cd.recall());
            if (baseline) {
                const Run patch = run(m.image, sam::nodes::ScoringMode::per_patch);
                tp += patch.seconds;
                const auto pp = points(patch.nodes);
                auto cp = sam::train::match_greedy(pp, m.changepoints, match);
                total_p += cp;
                // Same nodes: one-to-one within one grid step.
                auto same = sam::train::match_greedy(dp, pp, model.params.grid_step * 1.01 + 1e-9);
                double worst = 0;
                for (std::size_t i = 0; i < dense.grid.scores.size(); ++i)
                    worst = std::max(worst, double(std::abs(dense.grid.scores[i] - patch.grid.scores[i])));
                // dense_exact: the dense path at per-patch's sampling; its nodes should be per-patch's.
                const Run exact = run(m.image, sam::nodes::ScoringMode::dense_exact);
                te_total += exact.seconds;
                std::size_t identical = 0;
                for (std::size_t i = 0; i < std::min(exact.nodes.size(), patch.nodes.size()); ++i)
                    identical += exact.nodes[i].x == patch.nodes[i].x && exact.nodes[i].y == patch.nodes[i].y;
                const std::size_t count = std::max(exact.nodes.size(), patch.nodes.size());
                exact_identical += identical;
                exact_count += count;
                std::printf(" %9.2f %5d %5d %7.0fx %8.4f %d/%d/%d %8.3f %zu/%zu", patch.seconds, cp.predicted, cp.matched,
                            patch.seconds / best, worst, same.matched, same.predicted, same.annotated, exact.seconds,
                            identical, count);
            }
            std::printf("\n");
            std::fflush(stdout);
        }
        std::printf("TOTAL dense: P %.3f R %.3f (%d/%d predicted, %d annotated), node stage %.3f s\n", total_d.precision(),
                    total_d.recall(), total_d.matched, total_d.predicted, total_d.annotated, td);
        if (baseline) {
            std::printf("TOTAL per-patch: P %.3f R %.3f (%d/%d predicted), %.2f s, ratio %.0fx\n", total_p.precision(),
                        total_p.recall(), total_p.matched, total_p.predicted, tp, tp / td);
            std::printf("TOTAL dense-exact: %zu of %zu nodes identical to per-patch (same position, same order), %.3f s, "
                        "per-patch / dense-exact %.0fx\n", exact_identical, exact_count, te_total, tp / te_total);
        }
        return 0;
    });
}
