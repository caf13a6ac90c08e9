#include "sam/train/node_trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/nn/model_file.hpp"
#include "sam/nn/runtime.hpp"
#include "sam/nn/supcon.hpp"

namespace sam::train {

namespace {

using Clock = std::chrono::steady_clock;

struct Batcher {
    const std::vector<Sample>& samples;
    const std::vector<nodes::ScaledMap>& maps;
    int patch;
    const AugmentOptions& augment;

    // Draws n samples; returns (views * n, 3, P, P) patches (view-major) and labels (n).
    std::pair<torch::Tensor, torch::Tensor> draw(std::mt19937_64& rng, int n, int views) const {
        std::vector<std::size_t> pick(static_cast<std::size_t>(n));
        for (auto& k : pick) k = static_cast<std::size_t>(rng() % samples.size());
        std::vector<cv::Mat> patches;
        for (int v = 0; v < views; ++v)
            for (std::size_t k : pick) {
                const Sample& s = samples[k];
                patches.push_back(extract_patch(maps[static_cast<std::size_t>(s.map)], s.point, patch, augment, rng, true));
            }
        auto labels = torch::empty({n}, torch::kLong);
        for (int i = 0; i < n; ++i) labels[i] = samples[pick[static_cast<std::size_t>(i)]].label;
        return {nn::patches_to_tensor(patches), labels};
    }
};

double cosine_lr(double base, int step, int steps) {
    return base * 0.5 * (1 + std::cos(std::numbers::pi * step / std::max(1, steps)));
}

void set_lr(torch::optim::Adam& opt, double lr) {
    for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
}

std::vector<torch::Tensor> params_of(std::initializer_list<torch::nn::Module*> modules) {
    std::vector<torch::Tensor> out;
    for (auto* m : modules)
        for (auto& p : m->parameters()) out.push_back(p);
    return out;
}

std::string optimizer_bytes(torch::optim::Adam& opt) {
    torch::serialize::OutputArchive a;
    opt.save(a);
    std::ostringstream out;
    a.save_to(out);
    return out.str();
}

void load_optimizer(torch::optim::Adam& opt, const std::string& bytes) {
    std::istringstream in(bytes);
    torch::serialize::InputArchive a;
    a.load_from(in);
    opt.load(a);
}

}  // namespace

nodes::NodeModel train_node_model(const std::vector<TrainingMap>& maps, const NodeTrainOptions& o) {
    std::size_t positives = 0;
    for (const auto& m : maps) positives += m.changepoints.size();
    if (positives == 0) throw std::invalid_argument("no annotated changepoint in the training maps");
    nn::set_threads(o.threads);
    torch::manual_seed(o.seed);

    nodes::NodeModel model;
    model.params = o.params;
    model.net = nodes::NodeNet(o.net);
    auto& net = model.net;

    SamplerOptions so = o.sampler;
    so.positive_radius = o.params.positive_radius;
    const auto samples = sample_points(maps, so, o.seed);
    std::vector<nodes::ScaledMap> scaled;
    for (const auto& m : maps) scaled.push_back(nodes::scale_map(m.image, o.params.input_scale));
    Batcher batcher{samples, scaled, o.net.patch_size, o.augment};
    std::mt19937_64 rng(o.seed * 0x9E3779B97F4A7C15ULL + 1);

    const int pre_steps = o.pretrain ? o.pretrain_steps : 0;
    const int total = pre_steps + o.finetune_steps;
    int done = 0;
    double previous_seconds = 0;
    std::string optimizer_state;
    if (o.resume && !o.checkpoint.empty() && std::filesystem::exists(o.checkpoint)) {
        nn::ModelFile ck = nn::read_model_file(o.checkpoint, "node-checkpoint");
        if (ck.card.value("seed", std::uint64_t{0}) != o.seed || ck.card.value("total_steps", -1) != total)
            throw Error(o.checkpoint + ": checkpoint is of another run (seed or step count differ)");
        nn::load_weights(*net, ck);
        done = ck.card.at("done").get<int>();
        previous_seconds = ck.card.value("seconds", 0.0);
        std::istringstream rs(ck.card.at("rng").get<std::string>());
        rs >> rng;
        // The optimizer state belongs to the phase it was saved in; a checkpoint taken at the
        // end of pre-training resumes into a fresh fine-tuning optimizer, as an unbroken run does.
        const bool saved_in_pretrain = ck.card.value("phase", std::string()) == "pretrain";
        if (saved_in_pretrain == (done < pre_steps)) optimizer_state = io::read_all(o.checkpoint + ".optim");
    }

    const auto start = Clock::now();
    auto seconds = [&] { return previous_seconds + std::chrono::duration<double>(Clock::now() - start).count(); };
    const double seconds_at_start = previous_seconds;
    const int done_at_start = done;
    double running = 0;
    int running_n = 0;
    auto report = [&](const char* phase, int step, int steps, double loss) {
        running = running_n == 0 ? loss : 0.9 * running + 0.1 * loss;
        ++running_n;
        if (!o.progress) return;
        TrainProgress p;
        p.phase = phase;
        p.step = step;
        p.steps = steps;
        p.loss = running;
        p.elapsed_s = seconds();
        const int ran = done - done_at_start;
        p.eta_s = ran > 0 ? (p.elapsed_s - seconds_at_start) / ran * (total - done) : 0;
        o.progress(p);
    };
    auto save_checkpoint = [&](torch::optim::Adam& opt, const char* phase) {
        if (o.checkpoint.empty()) return;
        std::ostringstream rs;
        rs << rng;
        nlohmann::json card = {{"model_type", "node-checkpoint"}, {"done", done}, {"total_steps", total},
                               {"seed", o.seed}, {"rng", rs.str()}, {"seconds", seconds()}, {"phase", phase},
                               {"architecture", o.net.to_json()}};
        io::write_all(o.checkpoint + ".optim", optimizer_bytes(opt), true);
        nn::write_model_file(o.checkpoint, card, *net, true);
    };

    if (done < pre_steps) {
        net->train();
        torch::optim::Adam opt(params_of({net->encoder().ptr().get(), net->projection().ptr().get()}),
                               torch::optim::AdamOptions(o.pretrain_lr));
        if (!optimizer_state.empty()) load_optimizer(opt, optimizer_state);
        optimizer_state.clear();
        for (; done < pre_steps;) {
            set_lr(opt, cosine_lr(o.pretrain_lr, done, pre_steps));
            auto [x, y] = batcher.draw(rng, o.batch, 2);
            auto z = net->embed(x);
            auto loss = nn::supcon_loss(z, torch::cat({y, y}), o.temperature);
            opt.zero_grad();
            loss.backward();
            opt.step();
            ++done;
            report("pretrain", done, pre_steps, loss.item<double>());
            if (done % o.checkpoint_every == 0 || done == pre_steps) save_checkpoint(opt, "pretrain");
        }
        running_n = 0;
    }
    if (done < total) {
        net->train();
        torch::optim::Adam opt(params_of({net->encoder().ptr().get(), net->head().ptr().get()}),
                               torch::optim::AdamOptions(o.finetune_lr));
        if (!optimizer_state.empty()) load_optimizer(opt, optimizer_state);
        for (; done < total;) {
            const int step = done - pre_steps;
            set_lr(opt, cosine_lr(o.finetune_lr, step, o.finetune_steps));
            auto [x, y] = batcher.draw(rng, o.batch, 1);
            auto logits = net->forward(x);
            auto loss = torch::binary_cross_entropy_with_logits(logits, y.to(torch::kFloat32));
            opt.zero_grad();
            loss.backward();
            opt.step();
            ++done;
            report("finetune", step + 1, o.finetune_steps, loss.item<double>());
            if (done % o.checkpoint_every == 0 || done == total) save_checkpoint(opt, "finetune");
        }
    }
    net->eval();

    nlohmann::json data = nlohmann::json::array();
    int cps = 0;
    for (const auto& m : maps) {
        data.push_back({{"name", m.name}, {"source", m.source}, {"changepoints", m.changepoints.size()}});
        cps += static_cast<int>(m.changepoints.size());
    }
    int npos = 0;
    for (const auto& s : samples) npos += s.label;
    model.card["training"] = {
        {"maps", data},
        {"changepoints", cps},
        {"seed", o.seed},
        {"threads", o.threads},
        {"pretrain", o.pretrain},
        {"pretrain_steps", pre_steps},
        {"finetune_steps", o.finetune_steps},
        {"batch", o.batch},
        {"optimizer", "adam, cosine decay"},
        {"pretrain_lr", o.pretrain_lr},
        {"finetune_lr", o.finetune_lr},
        {"supcon_temperature", o.temperature},
        {"samples", {{"positive", npos}, {"negative", static_cast<int>(samples.size()) - npos},
                     {"positive_radius", so.positive_radius}, {"per_changepoint", so.positives_per_changepoint},
                     {"negative_ratio", so.negative_ratio}, {"negative_margin", so.margin()},
                     {"hard_fraction", so.hard_fraction}, {"route_fraction", so.route_fraction},
                     {"structure_fraction", so.structure_fraction}}},
        {"augment", {{"rotate", o.augment.rotate}, {"scale", {o.augment.min_scale, o.augment.max_scale}},
                     {"flip", o.augment.flip}, {"jitter", o.augment.jitter}}},
        {"seconds", seconds()},
    };
    return model;
}

MatchCounts match_greedy(const std::vector<cv::Point2d>& predicted, const std::vector<cv::Point2d>& annotated, double radius) {
    struct Pair { double d; std::size_t p, a; };
    std::vector<Pair> pairs;
    for (std::size_t i = 0; i < predicted.size(); ++i)
        for (std::size_t j = 0; j < annotated.size(); ++j) {
            const double d = std::hypot(predicted[i].x - annotated[j].x, predicted[i].y - annotated[j].y);
            if (d < radius) pairs.push_back({d, i, j});
        }
    std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
    std::vector<bool> up(predicted.size()), ua(annotated.size());
    MatchCounts c;
    c.predicted = static_cast<int>(predicted.size());
    c.annotated = static_cast<int>(annotated.size());
    for (const auto& p : pairs)
        if (!up[p.p] && !ua[p.a]) {
            up[p.p] = ua[p.a] = true;
            ++c.matched;
        }
    return c;
}

Validation validate_node_model(nodes::NodeModel& model, const std::vector<TrainingMap>& maps, bool tune) {
    std::vector<nodes::ScoreGrid> grids;
    for (const auto& m : maps)
        grids.push_back(nodes::score_grid(m.image, model, model.params.grid_step, nodes::ScoringMode::dense));
    auto evaluate = [&](double threshold, double radius) {
        MatchCounts total;
        nodes::ClusterOptions c{threshold, radius, model.params.min_convexity, 1};
        for (std::size_t i = 0; i < maps.size(); ++i) {
            std::vector<cv::Point2d> pred;
            for (const auto& p : nodes::grow_compact_clusters(grids[i], c)) pred.emplace_back(p.x, p.y);
            total += match_greedy(pred, maps[i].changepoints, model.params.match_radius);
        }
        return total;
    };
    Validation v;
    for (const auto& m : maps) v.maps.push_back(m.name);
    v.threshold = model.params.threshold;
    v.cluster_radius = model.params.cluster_radius;
    if (tune) {
        double best = -1;
        const double r0 = std::max(model.params.positive_radius, 12.0);
        for (double radius : {0.5 * r0, 0.8 * r0, r0, 1.3 * r0, 1.7 * r0, 2.2 * r0, 2.7 * r0, 3.3 * r0})
            for (double t : {0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.85, 0.9, 0.93, 0.95, 0.97, 0.98, 0.99, 0.995}) {
                const double f = evaluate(t, std::max(radius, 1.5 * model.params.grid_step)).f1();
                if (f > best) {
                    best = f;
                    v.threshold = t;
                    v.cluster_radius = std::max(radius, 1.5 * model.params.grid_step);
                }
            }
        model.params.threshold = v.threshold;
        model.params.cluster_radius = v.cluster_radius;
    }
    v.counts = evaluate(v.threshold, v.cluster_radius);
    return v;
}

}  // namespace sam::train
