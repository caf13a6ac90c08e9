#include "sam/edges/assemble.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>

#include "sam/graph/ops.hpp"

namespace sam::edges {

std::vector<CandidateEdge> decode_assignment(const torch::Tensor& assignment, const std::vector<Neighbour>& nbrs,
                                             const std::vector<NodePoint>& nodes, int src, int num_behaviours,
                                             double threshold, double scale) {
    auto a = assignment.to(torch::kFloat64).contiguous();
    const int64_t k = a.size(0) - 1, n = a.size(1) - 1;
    auto acc = a.accessor<double, 2>();
    std::vector<CandidateEdge> out;
    for (int64_t i = 0; i < k && i < static_cast<int64_t>(nbrs.size()); ++i) {
        for (int64_t c = 0; c < n; ++c) {
            if (acc[i][c] <= threshold) continue;
            CandidateEdge e;
            e.src = src;
            e.dst = nbrs[static_cast<std::size_t>(i)].index;
            e.behaviour = static_cast<int>(c % num_behaviours);
            e.slot = static_cast<int>(c / num_behaviours);
            e.score = acc[i][c];
            e.scale = scale;
            const auto& p = nodes[static_cast<std::size_t>(src)];
            const auto& q = nodes[static_cast<std::size_t>(e.dst)];
            e.length = std::hypot(q.x - p.x, q.y - p.y);
            out.push_back(e);
        }
    }
    return out;
}

Vec2 implied_heading(const BehaviourSet& set, const CandidateEdge& e, const std::vector<NodePoint>& nodes) {
    const auto& p = nodes[static_cast<std::size_t>(e.src)];
    const auto& q = nodes[static_cast<std::size_t>(e.dst)];
    double dx = q.x - p.x, dy = q.y - p.y;
    const double len = std::hypot(dx, dy);
    if (len <= 0) return {};
    dx /= len;
    dy /= len;
    const auto& name = set.contains(e.behaviour) ? set.name(e.behaviour) : std::string();
    if (name == "go-forward") return {dx, dy};
    // Image y points down: on screen, left of heading (hx, hy) is (hy, -hx).
    if (name == "turn-left") return {-dy, dx};
    if (name == "turn-right") return {dy, -dx};
    return {};
}

namespace {

// Heading of slot 0 minus heading of slot 1 (the two are opposite), summed over edges.
Vec2 slot_axis(const std::vector<CandidateEdge>& edges, const std::vector<NodePoint>& nodes, const BehaviourSet& set) {
    Vec2 r;
    for (const auto& e : edges) {
        const auto h = implied_heading(set, e, nodes);
        const double sign = e.slot == 0 ? 1.0 : e.slot == 1 ? -1.0 : 0.0;
        r.x += sign * h.x;
        r.y += sign * h.y;
    }
    return r;
}

}  // namespace

std::vector<CandidateEdge> merge_scales(const std::vector<std::vector<CandidateEdge>>& scales,
                                        const std::vector<NodePoint>& nodes, const BehaviourSet& set,
                                        MergeStats* stats) {
    MergeStats local;
    local.candidates.assign(scales.size(), 0);
    local.kept.assign(scales.size(), 0);
    // Per node: candidates with their scale index.
    std::map<int, std::vector<std::pair<CandidateEdge, std::size_t>>> pool;
    for (std::size_t s = 0; s < scales.size(); ++s) {
        local.candidates[s] = scales[s].size();
        std::map<int, std::vector<CandidateEdge>> by_src;
        for (const auto& e : scales[s]) by_src[e.src].push_back(e);
        for (auto& [src, edges] : by_src) {
            auto& have = pool[src];
            if (!have.empty()) {
                std::vector<CandidateEdge> prev;
                for (const auto& [e, i] : have) prev.push_back(e);
                const auto ref = slot_axis(prev, nodes, set);
                const auto mine = slot_axis(edges, nodes, set);
                if (ref.x * mine.x + ref.y * mine.y < 0) {
                    ++local.slot_swaps;
                    for (auto& e : edges)
                        if (e.slot == 0 || e.slot == 1) e.slot = 1 - e.slot;
                }
            }
            for (const auto& e : edges) have.emplace_back(e, s);
        }
    }
    std::vector<CandidateEdge> out;
    for (auto& [src, cands] : pool) {
        std::stable_sort(cands.begin(), cands.end(), [](const auto& a, const auto& b) {
            if (a.first.length != b.first.length) return a.first.length < b.first.length;
            return a.first.score > b.first.score;
        });
        std::set<std::pair<int, int>> used;
        std::set<int> linked;
        for (const auto& [e, s] : cands) {
            if (used.count({e.slot, e.behaviour}) || linked.count(e.dst)) continue;
            used.insert({e.slot, e.behaviour});
            linked.insert(e.dst);
            out.push_back(e);
            ++local.kept[s];
        }
    }
    if (stats) *stats = local;
    return out;
}

std::size_t enforce_structural_constraint(Sam& sam) {
    auto& g = sam.graph();
    std::vector<EdgeId> remove;
    for (auto v : sam.nodes()) {
        std::map<std::pair<int, int>, EdgeId> best;
        for (auto e : boost::make_iterator_range(boost::out_edges(v, g))) {
            const auto key = std::make_pair(sam.edge(e).slot, sam.edge(e).behaviour);
            auto it = best.find(key);
            if (it == best.end()) {
                best.emplace(key, e);
                continue;
            }
            const double mine = sam.edge(e).score.value_or(0.0);
            const double theirs = sam.edge(it->second).score.value_or(0.0);
            if (mine > theirs) {
                remove.push_back(it->second);
                it->second = e;
            } else {
                remove.push_back(e);
            }
        }
    }
    // Match by property address: descriptors of a vecS out-edge list move when one is erased.
    std::set<const EdgeProps*> doomed;
    for (auto e : remove) doomed.insert(&g[e]);
    boost::remove_edge_if([&](EdgeId e) { return doomed.count(&g[e]) > 0; }, g);
    return remove.size();
}

std::size_t enforce_destination_degree(Sam& sam) {
    auto& g = sam.graph();
    std::set<const EdgeProps*> doomed;
    for (auto v : sam.nodes()) {
        if (sam.node(v).kind != NodeKind::destination) continue;
        std::optional<EdgeId> best;
        for (auto e : boost::make_iterator_range(boost::out_edges(v, g))) {
            if (!best || sam.edge(e).score.value_or(0.0) > sam.edge(*best).score.value_or(0.0)) {
                if (best) doomed.insert(&g[*best]);
                best = e;
            } else {
                doomed.insert(&g[e]);
            }
        }
    }
    boost::remove_edge_if([&](EdgeId e) { return doomed.count(&g[e]) > 0; }, g);
    return doomed.size();
}

std::size_t drop_unpaired_edges(Sam& sam, bool drop) {
    auto& g = sam.graph();
    const auto& set = sam.behaviours();
    // An edge whose reverse the constraint removed gets its reverse back in a heading slot
    // where the reversed behaviour is still free (a destination only when it has no exit);
    // failing that it goes. Removing an edge whose reverse is missing never takes away another
    // edge's reverse, so one pass leaves every remaining edge paired.
    auto is_free = [&](NodeId at, int behaviour, int slot) {
        if (sam.node(at).kind == NodeKind::destination && boost::out_degree(at, g) > 0) return false;
        for (auto e : boost::make_iterator_range(boost::out_edges(at, g)))
            if (sam.edge(e).behaviour == behaviour && sam.edge(e).slot == slot) return false;
        return true;
    };
    std::set<const EdgeProps*> doomed;
    std::size_t next_id = sam.num_edges();
    for (auto e : sam.edges()) {
        const auto u = sam.source(e), v = sam.target(e);
        if (sam.find_edge(v, u)) continue;
        const int b = set.contains(sam.edge(e).behaviour) ? set.reverse(sam.edge(e).behaviour) : sam.edge(e).behaviour;
        const int preferred = slot_towards(sam, v, u, b);
        std::optional<int> slot;
        if (is_free(v, b, preferred)) slot = preferred;
        const bool touches_destination =
            sam.node(u).kind == NodeKind::destination || sam.node(v).kind == NodeKind::destination;
        if (!slot) {
            if (drop || touches_destination) doomed.insert(&g[e]);
            continue;
        }
        EdgeProps p = sam.edge(e);
        p.behaviour = b;
        p.slot = *slot;
        p.id = "e" + std::to_string(next_id++) + "r";
        p.extra.clear();
        sam.add_edge(v, u, std::move(p));
    }
    boost::remove_edge_if([&](EdgeId e) { return doomed.count(&g[e]) > 0; }, g);
    return doomed.size();
}

AssembleStats assemble(Sam& sam, const std::vector<CandidateEdge>& edges) {
    clear_edges(sam);
    AssembleStats st;
    const auto verts = sam.nodes();
    for (const auto& e : edges) {
        if (e.src < 0 || e.dst < 0 || static_cast<std::size_t>(e.src) >= verts.size() ||
            static_cast<std::size_t>(e.dst) >= verts.size())
            throw std::out_of_range("assemble: edge node index out of range");
        EdgeProps p;
        p.behaviour = e.behaviour;
        p.slot = e.slot;
        p.score = e.score;
        p.scale = e.scale;
        sam.add_edge(verts[static_cast<std::size_t>(e.src)], verts[static_cast<std::size_t>(e.dst)], std::move(p));
        ++st.predicted;
    }
    st.reverse_added = make_bidirectional(sam);
    st.removed = enforce_structural_constraint(sam);
    // The constraint may have removed one direction of a pair, and a destination may have
    // gathered several exits: fix both so that the output validates.
    st.removed += enforce_destination_degree(sam);
    // Dropping the edges that stay unpaired would make every output validate, but costs
    // recall of true edges (measured on the tiny T-junction test: 0.83 -> 0.67), so only those
    // at destinations go (a destination's single exit must be a consistent pair).
    st.unpaired_removed = drop_unpaired_edges(sam, /*drop=*/false);
    return st;
}

}  // namespace sam::edges
