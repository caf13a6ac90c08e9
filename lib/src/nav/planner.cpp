#include "sam/nav/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <tuple>

#include "sam/error.hpp"
#include "sam/graph/geometry.hpp"

namespace sam::nav {

namespace {

// Edge descriptors of a vecS adjacency list carry a unique property pointer: a cheap key.
const void* key(EdgeId e) { return e.get_property(); }

struct EdgeIndex {
    std::vector<EdgeId> edges;
    std::map<const void*, int> index;
    explicit EdgeIndex(const Sam& sam) : edges(sam.edges()) {
        for (std::size_t i = 0; i < edges.size(); ++i) index[key(edges[i])] = static_cast<int>(i);
    }
    int of(EdgeId e) const { return index.at(key(e)); }
};

double weight(const Sam& sam, EdgeId e, Weight w) { return w == Weight::hops ? 1.0 : edge_length(sam, e); }

// Dijkstra over edge states: a state is "the robot is on edge i, heading to its target".
// seeds: (state, cost so far). Returns the plan to the first settled state ending at goal.
std::optional<Plan> search(const Sam& sam, const EdgeIndex& idx, const std::vector<std::pair<int, double>>& seeds,
                           NodeId goal, const PlanOptions& options, int start_state) {
    const std::size_t n = idx.edges.size();
    std::vector<double> dist(n, std::numeric_limits<double>::infinity());
    std::vector<int> prev(n, -1);
    using Item = std::pair<double, int>;  // (cost, state): ties broken by state index, deterministic
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    for (const auto& [s, c] : seeds) {
        if (c < dist[static_cast<std::size_t>(s)]) {
            dist[static_cast<std::size_t>(s)] = c;
            queue.emplace(c, s);
        }
    }
    const auto& g = sam.graph();
    while (!queue.empty()) {
        const auto [c, s] = queue.top();
        queue.pop();
        if (c > dist[static_cast<std::size_t>(s)]) continue;
        const EdgeId in = idx.edges[static_cast<std::size_t>(s)];
        const NodeId at = sam.target(in);
        if (at == goal) {
            Plan plan;
            plan.cost = c;
            for (int k = s; k >= 0; k = prev[static_cast<std::size_t>(k)]) plan.edges.push_back(idx.edges[static_cast<std::size_t>(k)]);
            std::reverse(plan.edges.begin(), plan.edges.end());
            return plan;
        }
        // A route does not pass through a destination (a room is no shortcut) unless asked,
        // except where the robot starts.
        if (sam.node(at).kind == NodeKind::destination && !options.through_destinations && s != start_state) continue;
        for (auto out : boost::make_iterator_range(boost::out_edges(at, g))) {
            if (!can_follow(sam, in, out)) continue;
            const int t = idx.of(out);
            const double nc = c + weight(sam, out, options.weight);
            if (nc < dist[static_cast<std::size_t>(t)]) {
                dist[static_cast<std::size_t>(t)] = nc;
                prev[static_cast<std::size_t>(t)] = s;
                queue.emplace(nc, t);
            }
        }
    }
    return std::nullopt;
}

}  // namespace

Weight parse_weight(const std::string& text) {
    if (text == "length") return Weight::length;
    if (text == "hops") return Weight::hops;
    throw UsageError("unknown edge weight '" + text + "' (length or hops)");
}

double edge_length(const Sam& sam, EdgeId e) {
    const auto& a = sam.node(sam.source(e));
    const auto& b = sam.node(sam.target(e));
    const double d = std::hypot(b.x - a.x, b.y - a.y);
    return std::isfinite(d) ? std::max(d, 1e-6) : 1e-6;
}

int arrival_slot(const Sam& sam, EdgeId e) {
    const NodeId u = sam.source(e), v = sam.target(e);
    if (auto rev = sam.find_edge(v, u)) {
        const int s = sam.edge(*rev).slot;
        if (s == 0 || s == 1) return 1 - s;
    }
    // No reverse edge: the slot whose go-forward heading points most nearly along e.
    const int fwd = sam.behaviours().index_of("go-forward");
    if (fwd < 0) return -1;
    const auto& a = sam.node(u);
    const auto& b = sam.node(v);
    const double dx = b.x - a.x, dy = b.y - a.y;
    int best = -1;
    double best_dot = 0.0;
    for (int s = 0; s < 2; ++s) {
        const auto h = slot_heading(sam, v, s, fwd, 1 - s);
        if (!h) continue;
        const double dot = h->dx * dx + h->dy * dy;
        if (best < 0 || dot > best_dot) {
            best = s;
            best_dot = dot;
        }
    }
    return best;
}

bool can_follow(const Sam& sam, EdgeId in, EdgeId out) {
    if (sam.target(in) != sam.source(out)) return false;
    if (sam.node(sam.target(in)).kind == NodeKind::destination) return true;
    const int s = arrival_slot(sam, in);
    return s < 0 || sam.edge(out).slot == s;
}

std::optional<Plan> plan_from_edge(const Sam& sam, EdgeId start, NodeId goal, const PlanOptions& options) {
    const EdgeIndex idx(sam);
    const int s = idx.of(start);
    auto plan = search(sam, idx, {{s, 0.0}}, goal, options, s);
    if (plan) plan->cost += weight(sam, start, options.weight);
    return plan;
}

std::optional<Plan> plan_from_node(const Sam& sam, NodeId start, NodeId goal, const PlanOptions& options) {
    if (start == goal) return Plan{};
    const EdgeIndex idx(sam);
    std::vector<std::pair<int, double>> seeds;
    for (auto out : boost::make_iterator_range(boost::out_edges(start, sam.graph())))
        seeds.emplace_back(idx.of(out), weight(sam, out, options.weight));
    return search(sam, idx, seeds, goal, options, -1);
}

std::string check_plan(const Sam& sam, const Plan& plan) {
    for (std::size_t i = 0; i < plan.edges.size(); ++i) {
        const auto& e = plan.edges[i];
        if (!sam.behaviours().contains(sam.edge(e).behaviour))
            return "edge " + sam.edge(e).id + " has behaviour " + std::to_string(sam.edge(e).behaviour) +
                   " outside the behaviour set";
        if (i == 0) continue;
        const auto& p = plan.edges[i - 1];
        if (sam.target(p) != sam.source(e))
            return "edges " + sam.edge(p).id + " and " + sam.edge(e).id + " do not join";
        if (!can_follow(sam, p, e))
            return "edge " + sam.edge(e).id + " leaves " + sam.node(sam.source(e)).id + " in slot " +
                   std::to_string(sam.edge(e).slot) + ", but the robot arrives there along " + sam.edge(p).id +
                   " in slot " + std::to_string(arrival_slot(sam, p));
    }
    return {};
}

}  // namespace sam::nav
