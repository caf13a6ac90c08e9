// sam-gln-bench: time of one GLN localisation step on one core, torch-free nav::Gln beside the
// LibTorch forward of the same network (the baseline), on random crops of 20 / 60 / 120 edges.
//   sam-gln-bench [MODEL.gln] [--crop-edges N] [--iters K]
// Without a model, a random-weights GLN of the default sizes is built and exported in memory.
// With a model, the LibTorch baseline has the file's architecture and random weights (the time
// does not depend on the values) and the max |difference| column is not meaningful.
// Prints median and mean ms per step; stdout only, one table.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "sam/nav/gln.hpp"
#include "sam/train/gln_trainer.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

struct Stats {
    double median = 0, mean = 0;
};
Stats stats(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    Stats s;
    s.median = v[v.size() / 2];
    for (double x : v) s.mean += x;
    s.mean /= static_cast<double>(v.size());
    return s;
}

sam::nav::Crop random_crop(int edges, int behaviours, std::mt19937& rng) {
    sam::nav::Crop c;
    const int nodes = std::max(2, edges * 2 / 3);
    for (int i = 0; i < nodes; ++i) {
        c.nodes.push_back(static_cast<sam::NodeId>(i));
        c.node_kind.push_back(static_cast<int>(rng() % 5 == 0));
    }
    for (int k = 0; k < edges; ++k) {
        c.edges.push_back(sam::EdgeId{});  // the GLN reads only the count
        const int s = static_cast<int>(rng() % static_cast<unsigned>(nodes));
        int d = static_cast<int>(rng() % static_cast<unsigned>(nodes - 1));
        if (d >= s) ++d;
        c.edge_src.push_back(s);
        c.edge_dst.push_back(d);
        c.edge_behaviour.push_back(static_cast<int>(rng() % static_cast<unsigned>(behaviours)));
        c.edge_slot.push_back(0);
    }
    c.centre = 0;
    return c;
}

int usage() {
    std::fprintf(stderr, "usage: sam-gln-bench [MODEL.gln] [--crop-edges N] [--iters K]\n");
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    std::string model;
    std::vector<int> sizes{20, 60, 120};
    int iters = 300;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if ((a == "--crop-edges" || a == "--iters") && i + 1 < argc) {
            const int v = std::atoi(argv[++i]);
            if (v < 1) return usage();
            if (a == "--iters") iters = v;
            else sizes = {v};
        } else if (a == "-h" || a == "--help") {
            usage();
            return 0;
        } else if (!a.empty() && a[0] != '-' && model.empty()) {
            model = a;
        } else {
            return usage();
        }
    }
    try {
        torch::set_num_threads(1);
        torch::manual_seed(0);
        sam::nav::GlnArchitecture arch;
        std::string bytes;
        if (model.empty()) {
            sam::train::GlnNet tmp(arch);
            bytes = sam::train::serialize_gln(tmp, {{"note", "sam-gln-bench random weights"}});
        }
        const auto t_load = Clock::now();  // read (with a model) + parse + transpose
        sam::nav::Gln gln = model.empty() ? sam::nav::Gln::parse(bytes, "<random>") : sam::nav::Gln::load(model);
        const double load_ms = ms_since(t_load);
        arch = gln.architecture();
        torch::manual_seed(0);
        sam::train::GlnNet net(arch);  // same seed as the exported one when no model is given
        net->eval();
        torch::NoGradGuard no_grad;

        std::printf("GLN T %d C %d F %d H %d blocks %d behaviours %d proximity %d; %s; 1 thread; %d iters\n",
                    arch.frames, arch.columns, arch.feature, arch.hidden, arch.blocks, arch.behaviours,
                    static_cast<int>(arch.proximity), model.empty() ? "random weights" : model.c_str(), iters);
        std::printf("nav::Gln load (read + parse + transpose): %.2f ms\n", load_ms);
        std::printf("%6s %6s %12s %12s %14s %14s %14s %12s\n", "edges", "nodes", "gln_med_ms", "gln_mean_ms",
                    "torch_med_ms", "torch+batch_ms", "speedup(med)", "max|diff|");
        std::mt19937 rng(1);
        std::uniform_real_distribution<float> u(0.0f, 4.0f);
        for (int edges : sizes) {
            const auto crop = random_crop(edges, arch.behaviours, rng);
            sam::train::GlnSample s;
            s.frames.resize(static_cast<std::size_t>(arch.frames * arch.columns));
            for (auto& v : s.frames) v = u(rng);
            s.crop = crop;
            s.target = 0;
            sam::nav::Gln::Scores sc;
            for (int i = 0; i < 20; ++i) gln.score(s.frames, crop, sc);  // warm the scratch
            std::vector<double> tg, tt, tb;
            for (int i = 0; i < iters; ++i) {
                const auto t0 = Clock::now();
                gln.score(s.frames, crop, sc);
                tg.push_back(ms_since(t0));
            }
            const auto batch = net->make_batch({&s});
            for (int i = 0; i < 10; ++i) net->forward(batch);
            for (int i = 0; i < iters; ++i) {
                const auto t0 = Clock::now();
                auto out = net->forward(batch);
                (void)out.edge_logits.data_ptr<float>();
                tt.push_back(ms_since(t0));
            }
            for (int i = 0; i < iters / 3 + 1; ++i) {
                const auto t0 = Clock::now();
                auto out = net->forward(net->make_batch({&s}));
                (void)out.edge_logits.data_ptr<float>();
                tb.push_back(ms_since(t0));
            }
            auto out = net->forward(batch);
            double diff = 0;
            for (int k = 0; k < edges; ++k) diff = std::max(diff, static_cast<double>(std::abs(out.edge_logits[k].item<float>() - sc.edge_logits[static_cast<std::size_t>(k)])));
            const auto g = stats(tg), t = stats(tt), b = stats(tb);
            std::printf("%6d %6zu %12.4f %12.4f %14.4f %14.4f %14.1f %12.2e\n", edges, crop.nodes.size(), g.median, g.mean,
                        t.median, b.median, t.median / g.median, diff);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sam-gln-bench: %s\n", e.what());
        return 1;
    }
    return 0;
}
