#include "sam/edges/train.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <numeric>
#include <stdexcept>

#include "sam/edges/assemble.hpp"
#include "sam/edges/sinkhorn.hpp"
#include "sam/nn/supcon.hpp"

namespace sam::edges {

std::vector<std::vector<std::pair<int, int>>> out_classes(const Sam& gt) {
    const auto verts = gt.nodes();
    std::map<NodeId, int> index;
    for (std::size_t i = 0; i < verts.size(); ++i) index[verts[i]] = static_cast<int>(i);
    const int nb = static_cast<int>(gt.behaviours().size());
    std::vector<std::vector<std::pair<int, int>>> out(verts.size());
    for (auto e : gt.edges()) {
        const int s = index.at(gt.source(e)), d = index.at(gt.target(e));
        auto& list = out[static_cast<std::size_t>(s)];
        if (std::any_of(list.begin(), list.end(), [&](const auto& p) { return p.first == d; })) continue;
        list.emplace_back(d, class_of(gt.edge(e).behaviour, gt.edge(e).slot, nb));
    }
    return out;
}

EdgeSample make_sample(const cv::Mat& prepared, const std::vector<NodePoint>& nodes,
                       const std::vector<std::pair<int, int>>& out, int v, const CropOptions& crop,
                       const BehaviourSet& set, const CropTransform& t) {
    EdgeSample s;
    auto nbrs = select_neighbours(nodes, v, crop, t);
    s.x = render_input(prepared, nodes[static_cast<std::size_t>(v)], nbrs, crop, t);
    s.valid = static_cast<int>(nbrs.size());
    s.cls.assign(static_cast<std::size_t>(crop.k), -1);
    const int nb = static_cast<int>(set.size());
    std::vector<bool> used(static_cast<std::size_t>(nb) * 64, false);
    for (std::size_t i = 0; i < nbrs.size(); ++i) {
        for (const auto& [dst, c] : out) {
            if (dst != nbrs[i].index) continue;
            int b = c % nb;
            const int slot = c / nb;
            if (t.mirror) b = set.mirrored(b);
            const int cls = class_of(b, slot, nb);
            if (used[static_cast<std::size_t>(cls)]) break;
            used[static_cast<std::size_t>(cls)] = true;
            s.cls[i] = cls;
            s.junction |= 1 << b;
        }
    }
    return s;
}

CropTransform random_transform(std::mt19937_64& rng, const AugmentOptions& a) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    CropTransform t;
    t.rotation_rad = (2 * u(rng) - 1) * a.max_rotation_rad;
    t.scale = a.min_scale + (a.max_scale - a.min_scale) * u(rng);
    t.mirror = a.mirror && u(rng) < 0.5;
    const double r = a.jitter * std::sqrt(u(rng)), th = 2 * M_PI * u(rng);
    t.shift_x = r * std::cos(th);
    t.shift_y = r * std::sin(th);
    return t;
}

void perturb_nodes(std::vector<NodePoint>& nodes, std::vector<std::pair<int, int>>& out, int& v, std::mt19937_64& rng,
                   const AugmentOptions& a) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::normal_distribution<double> n(0.0, 1.0);
    std::vector<int> index(nodes.size(), -1);
    std::vector<NodePoint> kept;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        const bool centre = static_cast<int>(i) == v;
        // Destinations are given by the user: never dropped, never moved.
        const bool dest = nodes[i].destination;
        if (!centre && !dest && u(rng) < a.node_drop) continue;
        NodePoint p = nodes[i];
        if (!dest && a.node_jitter > 0) {
            p.x += a.node_jitter * n(rng);
            p.y += a.node_jitter * n(rng);
        }
        index[i] = static_cast<int>(kept.size());
        kept.push_back(p);
        if (!dest && u(rng) < a.node_spurious) {
            const double r = a.spurious_min + (a.spurious_max - a.spurious_min) * u(rng), th = 2 * M_PI * u(rng);
            kept.push_back({nodes[i].x + r * std::cos(th), nodes[i].y + r * std::sin(th), false});
        }
    }
    std::vector<std::pair<int, int>> remapped;
    for (const auto& [dst, c] : out)
        if (dst >= 0 && static_cast<std::size_t>(dst) < index.size() && index[static_cast<std::size_t>(dst)] >= 0)
            remapped.emplace_back(index[static_cast<std::size_t>(dst)], c);
    v = index[static_cast<std::size_t>(v)];
    nodes = std::move(kept);
    out = std::move(remapped);
}

torch::Tensor slot_invariant_loss(const torch::Tensor& log_plan, const torch::Tensor& cls, const torch::Tensor& valid,
                                  int num_behaviours, int num_slots) {
    const int64_t b = cls.size(0), k = cls.size(1), n = static_cast<int64_t>(num_behaviours) * num_slots;
    auto build = [&](bool swap) {
        auto target = torch::zeros({b, k + 1, n + 1}, log_plan.options());
        auto c = cls.clone();
        if (swap && num_slots == 2) {
            auto has = c >= 0;
            auto slot = torch::div(c, num_behaviours, "floor");
            auto beh = c - slot * num_behaviours;
            c = torch::where(has, (1 - slot) * num_behaviours + beh, c);
        }
        auto col = torch::where(c >= 0, c, torch::full_like(c, n));  // no edge -> dustbin column
        target.slice(1, 0, k).scatter_(2, col.unsqueeze(2), 1.0);
        // Padding rows are trivially right: leave them out of the loss.
        target.slice(1, 0, k).mul_(valid.unsqueeze(2).to(log_plan.dtype()));
        // Classes no neighbour takes belong to the dustbin row.
        auto taken = target.slice(1, 0, k).sum(1).slice(1, 0, n);  // (B, N)
        target.select(1, k).slice(1, 0, n).copy_(1.0 - taken.clamp_max(1.0));
        auto norm = target.pow(2).sum({1, 2}).clamp_min(1.0);
        return -(target * log_plan).sum({1, 2}) / norm;
    };
    auto l0 = build(false);
    if (num_slots != 2) return l0;
    return torch::minimum(l0, build(true));
}

namespace {

struct Prepared {
    std::vector<cv::Mat> image;  // per map, prepared for the crop
    std::vector<std::vector<NodePoint>> nodes;
    std::vector<std::vector<std::vector<std::pair<int, int>>>> out;
    std::vector<std::pair<int, int>> all;  // (map, node)
};

Prepared prepare(const std::vector<EdgeTrainMap>& maps, const CropOptions& crop) {
    Prepared p;
    for (std::size_t m = 0; m < maps.size(); ++m) {
        p.image.push_back(prepare_map(maps[m].image, crop));
        p.nodes.push_back(node_points(maps[m].gt));
        p.out.push_back(out_classes(maps[m].gt));
        for (std::size_t v = 0; v < p.nodes.back().size(); ++v) p.all.emplace_back(static_cast<int>(m), static_cast<int>(v));
    }
    if (p.all.empty()) throw std::invalid_argument("train_phi_edge: no nodes in the training maps");
    return p;
}

void colour_jitter(torch::Tensor& x, std::mt19937_64& rng, double amp, bool stacked) {
    if (amp <= 0) return;
    std::uniform_real_distribution<double> u(-amp, amp);
    const double c = 1 + u(rng), b = u(rng);
    if (stacked) {
        auto rgb = x.slice(0, 0, 3);
        rgb.mul_(c).add_(b).clamp_(0, 1);
    } else {
        auto rgb = x.slice(1, 0, 3);
        rgb.mul_(c).add_(b).clamp_(0, 1);
    }
}

struct Batch {
    torch::Tensor x, cls, valid, junction;
};

Batch make_batch(const Prepared& p, const std::vector<EdgeTrainMap>& maps, const EdgeTrainOptions& o,
                 std::mt19937_64& rng, int size, int views) {
    std::uniform_int_distribution<std::size_t> pick(0, p.all.size() - 1);
    std::vector<torch::Tensor> xs;
    std::vector<int64_t> cls, valid, junction;
    const bool stacked = o.net.crop.encoding == Encoding::stacked;
    for (int i = 0; i < size; ++i) {
        const auto [m, v] = p.all[pick(rng)];
        const auto& set = maps[static_cast<std::size_t>(m)].gt.behaviours();
        auto t0 = random_transform(rng, o.augment);
        const auto& clean_nodes = p.nodes[static_cast<std::size_t>(m)];
        const auto& clean_out = p.out[static_cast<std::size_t>(m)][static_cast<std::size_t>(v)];
        std::vector<NodePoint> noisy_nodes;
        std::vector<std::pair<int, int>> noisy_out;
        int centre = v;
        const bool noisy = o.augment.node_noise > 0 && std::uniform_real_distribution<double>(0, 1)(rng) < o.augment.node_noise;
        if (noisy) {
            noisy_nodes = clean_nodes;
            noisy_out = clean_out;
            perturb_nodes(noisy_nodes, noisy_out, centre, rng, o.augment);
        }
        for (int view = 0; view < views; ++view) {
            auto t = view == 0 ? t0 : random_transform(rng, o.augment);
            t.mirror = t0.mirror;  // views of one sample share its labels
            auto s = make_sample(p.image[static_cast<std::size_t>(m)], noisy ? noisy_nodes : clean_nodes,
                                 noisy ? noisy_out : clean_out, centre, o.net.crop, set, t);
            colour_jitter(s.x, rng, o.augment.colour, stacked);
            xs.push_back(s.x);
            for (int c : s.cls) cls.push_back(c);
            for (int k = 0; k < o.net.crop.k; ++k) valid.push_back(k < s.valid ? 1 : 0);
            junction.push_back(s.junction);
        }
    }
    Batch b;
    b.x = torch::stack(xs);
    const auto n = static_cast<int64_t>(xs.size());
    b.cls = torch::tensor(cls, torch::kInt64).reshape({n, o.net.crop.k});
    b.valid = torch::tensor(valid, torch::kInt64).reshape({n, o.net.crop.k}).to(torch::kBool);
    b.junction = torch::tensor(junction, torch::kInt64);
    return b;
}

double mean_tail(const std::deque<double>& d) {
    return d.empty() ? 0.0 : std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
}

}  // namespace

PhiEdge train_phi_edge(const std::vector<EdgeTrainMap>& maps, const EdgeTrainOptions& o, EdgeTrainReport* report,
                       const TrainProgress& progress) {
    using clock = std::chrono::steady_clock;
    const auto t_start = clock::now();
    auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - t_start).count(); };
    torch::manual_seed(o.seed);
    std::mt19937_64 rng(o.seed);
    const auto p = prepare(maps, o.net.crop);
    PhiEdge net(o.net);
    net->train();
    EdgeTrainReport r;
    const int nb = o.net.num_behaviours, ns = o.net.num_slots;
    const bool stacked = o.net.crop.encoding == Encoding::stacked;
    const double total_steps = (o.supcon ? o.supcon_steps : 0) + o.steps;
    if (o.supcon && o.supcon_steps > 0) {
        // Pre-training: encoder + projection head.
        std::vector<torch::Tensor> params;
        for (auto& kv : net->named_parameters())
            if (kv.key().rfind("head.", 0) != 0 && kv.key() != "dustbin") params.push_back(kv.value());
        torch::optim::Adam opt(params, torch::optim::AdamOptions(o.supcon_lr));
        std::deque<double> tail;
        const double budget = o.time_budget_s > 0 ? o.time_budget_s * o.supcon_steps / total_steps : 0;
        for (int step = 0; step < o.supcon_steps; ++step) {
            if (budget > 0 && elapsed() > budget) break;
            auto b = make_batch(p, maps, o, rng, o.supcon_batch, 2);
            auto z = net->embed(b.x);
            torch::Tensor labels;
            if (stacked) {
                labels = b.junction;
            } else {
                // One row per neighbour slot: its behaviour (slots are arbitrary), or "none";
                // padding rows are left out.
                auto beh = torch::where(b.cls >= 0, torch::remainder(b.cls, nb), torch::full_like(b.cls, nb));
                auto keep = b.valid.reshape({-1});
                z = z.index({keep});
                labels = beh.reshape({-1}).index({keep});
            }
            auto loss = nn::supcon_loss(z, labels, o.temperature);
            opt.zero_grad();
            loss.backward();
            opt.step();
            tail.push_back(loss.item<double>());
            if (tail.size() > 50) tail.pop_front();
            ++r.supcon_steps_done;
            if (progress) progress("supcon", step + 1, o.supcon_steps, mean_tail(tail));
        }
        r.supcon_loss = mean_tail(tail);
    }
    {
        torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(o.lr));
        std::deque<double> tail;
        for (int step = 0; step < o.steps; ++step) {
            if (o.time_budget_s > 0 && elapsed() > o.time_budget_s) break;
            auto b = make_batch(p, maps, o, rng, o.batch, 1);
            auto scores = net->scores(b.x);
            auto lp = log_sinkhorn(scores, net->dustbin(), o.sinkhorn_iterations, b.valid);
            auto loss = slot_invariant_loss(lp, b.cls, b.valid, nb, ns).mean();
            opt.zero_grad();
            loss.backward();
            opt.step();
            tail.push_back(loss.item<double>());
            if (tail.size() > 50) tail.pop_front();
            ++r.steps_done;
            if (progress) progress("assign", step + 1, o.steps, mean_tail(tail));
        }
        r.loss = mean_tail(tail);
    }
    net->eval();
    r.seconds = elapsed();
    if (report) *report = r;
    return net;
}

}  // namespace sam::edges

#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "sam/error.hpp"
#include "sam/io/map_list.hpp"

namespace sam::edges {

std::vector<EdgeTrainMap> load_edge_maps(const std::string& source, const std::string& map_type) {
    std::vector<EdgeTrainMap> out;
    for (const auto& entry : io::list_maps(source)) {
        auto m = io::load_map(entry, map_type);
        out.push_back({std::move(m.name), std::move(m.image), std::move(m.sam)});
    }
    return out;
}

std::vector<EdgeTrainMap> select_edge_maps(const std::vector<EdgeTrainMap>& maps, const std::vector<std::string>& names,
                                           bool keep) {
    std::set<std::string> want(names.begin(), names.end()), seen;
    std::vector<EdgeTrainMap> out;
    for (const auto& m : maps) {
        const bool hit = want.count(m.name) > 0;
        if (hit) seen.insert(m.name);
        if (hit == keep) out.push_back(m);
    }
    for (const auto& n : want)
        if (!seen.count(n)) throw std::invalid_argument("no map named '" + n + "'");
    return out;
}

}  // namespace sam::edges

namespace sam::edges {

EdgeValidation validate_edge_model(LoadedEdgeModel& model, const std::vector<EdgeTrainMap>& maps,
                                   const PredictOptions& options) {
    EdgeValidation v;
    for (const auto& m : maps) {
        Sam pred = m.gt;
        clear_edges(pred);
        const auto t0 = std::chrono::steady_clock::now();
        predict_edges(model, m.image, pred, options);
        v.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        eval::EvalOptions eo;
        eo.edge_mode = eval::EdgeMode::paper;
        const auto ev = eval::evaluate(pred, m.gt, eo);
        v.edges += ev.counts.edges;
        v.behaviours += ev.counts.behaviours;
        v.per_map.emplace_back(m.name, ev.counts);
    }
    return v;
}

}  // namespace sam::edges
