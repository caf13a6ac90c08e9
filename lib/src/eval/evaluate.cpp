#include "sam/eval/evaluate.hpp"

#include <cmath>
#include <map>

namespace sam::eval {

const char* to_string(EdgeMode mode) { return mode == EdgeMode::paper ? "paper" : "end-to-end"; }

std::optional<EdgeMode> parse_edge_mode(const std::string& text) {
    if (text == "paper") return EdgeMode::paper;
    if (text == "end-to-end") return EdgeMode::end_to_end;
    return std::nullopt;
}

const char* to_string(DiffStatus status) {
    switch (status) {
    case DiffStatus::matched: return "matched";
    case DiffStatus::missed: return "missed";
    case DiffStatus::spurious: return "spurious";
    case DiffStatus::wrong_behaviour: return "wrong-behaviour";
    }
    return "?";
}

namespace {

double ratio(std::size_t num, std::size_t den, std::size_t other) {
    if (den == 0) return other == 0 ? 1.0 : 0.0;
    return static_cast<double>(num) / static_cast<double>(den);
}

std::string behaviour_name(const Sam& sam, int b) {
    return sam.behaviours().contains(b) ? sam.behaviours().name(b) : "#" + std::to_string(b);
}

}  // namespace

double Counts::precision() const { return ratio(tp, predicted, annotated); }
double Counts::recall() const { return ratio(tp, annotated, predicted); }
double Counts::f1() const {
    const double p = precision(), r = recall();
    return p + r > 0.0 ? 2.0 * p * r / (p + r) : 0.0;
}

Counts& Counts::operator+=(const Counts& o) {
    tp += o.tp;
    predicted += o.predicted;
    annotated += o.annotated;
    return *this;
}

TaskCounts& TaskCounts::operator+=(const TaskCounts& o) {
    nodes += o.nodes;
    edges += o.edges;
    behaviours += o.behaviours;
    destinations += o.destinations;
    return *this;
}

MapEvaluation evaluate(const Sam& pred, const Sam& gt, const EvalOptions& options) {
    MapEvaluation out;
    out.edge_mode = options.edge_mode;
    out.map_type = !gt.props().map_type.empty() ? gt.props().map_type : pred.props().map_type;
    if (options.radius) {
        out.radius = *options.radius;
    } else {
        out.radius = default_radius(out.map_type);
        if (out.map_type.empty())
            out.notes.push_back("map type unknown: matching radius " + std::to_string(static_cast<int>(out.radius)) + " px");
    }

    // Nodes: changepoints (task A) and destinations, each kind matched on its own.
    const NodeMatching cps = match_nodes(pred, gt, NodeKind::changepoint, out.radius);
    const NodeMatching dsts = match_nodes(pred, gt, NodeKind::destination, out.radius);
    out.counts.nodes = {cps.pairs.size(), cps.pred_count, cps.gt_count};
    out.counts.destinations = {dsts.pairs.size(), dsts.pred_count, dsts.gt_count};

    SamDiff& diff = out.diff;
    diff.pred_nodes.assign(pred.num_nodes(), NodeDiff{DiffStatus::spurious, std::nullopt, 0.0});
    diff.gt_nodes.assign(gt.num_nodes(), NodeDiff{DiffStatus::missed, std::nullopt, 0.0});
    for (const auto* m : {&cps, &dsts})
        for (const auto& [p, g] : m->pairs) {
            const double d = std::hypot(pred.node(p).x - gt.node(g).x, pred.node(p).y - gt.node(g).y);
            diff.pred_nodes[p] = {DiffStatus::matched, g, d};
            diff.gt_nodes[g] = {DiffStatus::matched, p, d};
        }

    // The annotated node each predicted node stands for, in the chosen edge mode.
    std::vector<std::optional<NodeId>> node_map(pred.num_nodes());
    if (options.edge_mode == EdgeMode::end_to_end) {
        for (auto v : pred.nodes()) node_map[v] = diff.pred_nodes[v].other;
    } else {
        std::size_t absent = 0;
        for (auto v : pred.nodes()) {
            node_map[v] = gt.find_node(pred.node(v).id);
            if (!node_map[v]) ++absent;
        }
        if (absent > 0)
            out.notes.push_back("paper edge mode: " + std::to_string(absent) + " of " + std::to_string(pred.num_nodes()) +
                                " predicted node ids are not in the annotation (their edges cannot match)");
    }
    if (pred.behaviours().names() != gt.behaviours().names() && pred.num_edges() > 0 && gt.num_edges() > 0)
        out.notes.push_back("the behaviour sets differ (" + pred.behaviours().to_spec() + " vs " + gt.behaviours().to_spec() +
                            "): behaviours compared by name");

    // Edges grouped by their annotated (src, dst); parallel edges pair up one to one.
    using Key = std::pair<NodeId, NodeId>;
    const auto pred_edges = pred.edges();
    const auto gt_edges = gt.edges();
    std::map<Key, std::vector<std::size_t>> gt_by_key, pred_by_key;
    for (std::size_t k = 0; k < gt_edges.size(); ++k)
        gt_by_key[{gt.source(gt_edges[k]), gt.target(gt_edges[k])}].push_back(k);
    diff.pred_edges.resize(pred_edges.size());
    diff.gt_edges.resize(gt_edges.size());
    for (std::size_t k = 0; k < pred_edges.size(); ++k) {
        diff.pred_edges[k] = {pred_edges[k], DiffStatus::spurious, std::nullopt};
        const auto s = node_map[pred.source(pred_edges[k])], t = node_map[pred.target(pred_edges[k])];
        if (s && t) pred_by_key[{*s, *t}].push_back(k);
    }
    for (std::size_t k = 0; k < gt_edges.size(); ++k) diff.gt_edges[k] = {gt_edges[k], DiffStatus::missed, std::nullopt};

    for (const auto& entry : pred_by_key) {
        // Plain references, not a structured binding: pair_up captures preds, and clang before
        // 16 cannot capture a structured binding in a lambda (C++20 P1091).
        const Key& key = entry.first;
        const std::vector<std::size_t>& preds = entry.second;
        const auto it = gt_by_key.find(key);
        if (it == gt_by_key.end()) continue;
        const auto& gts = it->second;
        std::vector<char> gt_used(gts.size(), 0), pred_used(preds.size(), 0);
        auto pair_up = [&](std::size_t pi, std::size_t gi, DiffStatus status) {
            const std::size_t pk = preds[pi], gk = gts[gi];
            diff.pred_edges[pk].status = diff.gt_edges[gk].status = status;
            diff.pred_edges[pk].other = gt_edges[gk];
            diff.gt_edges[gk].other = pred_edges[pk];
            pred_used[pi] = gt_used[gi] = 1;
        };
        // Same behaviour first (task C), then whatever is left (task B only).
        for (std::size_t pi = 0; pi < preds.size(); ++pi) {
            const std::string b = behaviour_name(pred, pred.edge(pred_edges[preds[pi]]).behaviour);
            for (std::size_t gi = 0; gi < gts.size(); ++gi)
                if (!gt_used[gi] && behaviour_name(gt, gt.edge(gt_edges[gts[gi]]).behaviour) == b) {
                    pair_up(pi, gi, DiffStatus::matched);
                    break;
                }
        }
        for (std::size_t pi = 0; pi < preds.size(); ++pi) {
            if (pred_used[pi]) continue;
            for (std::size_t gi = 0; gi < gts.size(); ++gi)
                if (!gt_used[gi]) {
                    pair_up(pi, gi, DiffStatus::wrong_behaviour);
                    break;
                }
        }
    }

    std::size_t same = 0, any = 0;
    for (const auto& e : diff.pred_edges) {
        same += e.status == DiffStatus::matched;
        any += e.status == DiffStatus::matched || e.status == DiffStatus::wrong_behaviour;
    }
    out.counts.edges = {any, pred_edges.size(), gt_edges.size()};
    out.counts.behaviours = {same, pred_edges.size(), gt_edges.size()};
    return out;
}

}  // namespace sam::eval
