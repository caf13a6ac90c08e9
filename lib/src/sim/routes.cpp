#include "sam/sim/routes.hpp"

#include <algorithm>

#include "sam/error.hpp"
#include "sam/nav/planner.hpp"
#include "sam/synth/random.hpp"

namespace sam::sim {

namespace {

Route route_of(const Sam& sam, const std::vector<EdgeId>& edges, Difficulty d) {
    Route r;
    r.edges = edges;
    r.nodes.push_back(sam.source(edges.front()));
    for (auto e : edges) r.nodes.push_back(sam.target(e));
    r.difficulty = to_string(d);
    r.goals = {r.nodes.back()};
    return r;
}

std::vector<NodeId> nodes_of(const Sam& sam, NodeKind kind) {
    std::vector<NodeId> out;
    for (auto v : sam.nodes())
        if (sam.node(v).kind == kind) out.push_back(v);
    return out;
}

// Every candidate of a difficulty, in a deterministic order.
std::vector<Route> candidates(const Sam& sam, Difficulty d, bool circuits) {
    const auto [lo, hi] = changepoint_range(d);
    const auto dests = nodes_of(sam, NodeKind::destination);
    std::vector<Route> out;
    if (!circuits) {
        for (auto s : dests)
            for (auto g : dests) {
                if (s == g) continue;
                const auto plan = nav::plan_from_node(sam, s, g);
                if (!plan || plan->edges.empty()) continue;
                const int cps = static_cast<int>(plan->edges.size()) - 1;
                if (cps >= lo && cps <= hi) out.push_back(route_of(sam, plan->edges, d));
            }
        return out;
    }
    for (auto s : dests)
        for (auto w : nodes_of(sam, NodeKind::changepoint)) {
            const auto there = nav::plan_from_node(sam, s, w);
            if (!there || there->edges.empty() || static_cast<int>(there->edges.size()) > hi) continue;
            const auto back = nav::plan_from_edge(sam, there->edges.back(), s);
            if (!back || back->edges.size() < 2) continue;
            std::vector<EdgeId> edges = there->edges;
            edges.insert(edges.end(), back->edges.begin() + 1, back->edges.end());
            const int cps = static_cast<int>(edges.size()) - 1;
            if (cps < lo || cps > hi) continue;
            Route r = route_of(sam, edges, d);
            r.goals = {w, s};
            r.circuit = true;
            out.push_back(std::move(r));
        }
    return out;
}

}  // namespace

const char* to_string(Difficulty d) {
    switch (d) {
    case Difficulty::easy: return "easy";
    case Difficulty::medium: return "medium";
    case Difficulty::hard: return "hard";
    }
    return "easy";
}

Difficulty parse_difficulty(const std::string& text) {
    if (text == "easy") return Difficulty::easy;
    if (text == "medium") return Difficulty::medium;
    if (text == "hard") return Difficulty::hard;
    throw UsageError("unknown route difficulty '" + text + "' (expected easy, medium or hard)");
}

std::pair<int, int> changepoint_range(Difficulty d) {
    switch (d) {
    case Difficulty::easy: return {2, 3};
    case Difficulty::medium: return {4, 5};
    case Difficulty::hard: return {6, 10};
    }
    return {2, 3};
}

std::vector<Route> make_routes(const Sam& truth, Difficulty d, int count, std::uint64_t seed) {
    std::vector<Route> pool;
    if (d == Difficulty::hard) pool = candidates(truth, d, true);
    if (pool.empty()) pool = candidates(truth, d, false);
    std::vector<Route> out;
    if (pool.empty() || count <= 0) return out;
    synth::Rng rng(synth::Rng::mix(seed, 31 + static_cast<std::uint64_t>(d)));
    std::vector<std::size_t> order(pool.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    while (static_cast<int>(out.size()) < count) {
        rng.shuffle(order);  // distinct routes first, then repeats of a fresh shuffle
        for (std::size_t i = 0; i < order.size() && static_cast<int>(out.size()) < count; ++i)
            out.push_back(pool[order[i]]);
    }
    return out;
}

std::optional<Route> make_route(const Sam& truth, Difficulty d, std::uint64_t seed) {
    auto routes = make_routes(truth, d, 1, seed);
    if (routes.empty()) return std::nullopt;
    return routes.front();
}

std::string check_route(const Sam& truth, const Route& route) {
    if (route.edges.empty()) return "no edges";
    if (route.nodes.size() != route.edges.size() + 1) return "nodes and edges disagree in number";
    for (std::size_t i = 0; i < route.edges.size(); ++i)
        if (truth.source(route.edges[i]) != route.nodes[i] || truth.target(route.edges[i]) != route.nodes[i + 1])
            return "edge " + std::to_string(i) + " does not join its nodes";
    nav::Plan plan;
    plan.edges = route.edges;
    if (auto why = nav::check_plan(truth, plan); !why.empty()) return why;
    if (truth.node(route.nodes.front()).kind != NodeKind::destination) return "start is not a destination";
    if (truth.node(route.nodes.back()).kind != NodeKind::destination) return "end is not a destination";
    for (std::size_t i = 1; i + 1 < route.nodes.size(); ++i)
        if (truth.node(route.nodes[i]).kind == NodeKind::destination) return "passes through a destination";
    if (route.goals.empty() || route.goals.back() != route.nodes.back()) return "last goal is not the last node";
    return {};
}

}  // namespace sam::sim
