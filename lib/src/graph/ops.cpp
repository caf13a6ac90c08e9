#include "sam/graph/ops.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "sam/graph/geometry.hpp"
#include "sam/graph/union_find.hpp"

namespace sam {

int slot_towards(const Sam& sam, NodeId at, NodeId towards, int behaviour) {
    const int fwd = sam.behaviours().index_of("go-forward");
    const auto& a = sam.node(at);
    const auto& b = sam.node(towards);
    const double dx = b.x - a.x, dy = b.y - a.y;
    int best = -1;
    double best_dot = -std::numeric_limits<double>::infinity();
    if (fwd >= 0) {
        for (int s = 0; s < 2; ++s) {
            const auto h = slot_heading(sam, at, s, fwd, 1 - s);
            if (!h) continue;
            const double dot = h->dx * dx + h->dy * dy;
            if (dot > best_dot) {
                best_dot = dot;
                best = s;
            }
        }
    }
    if (best >= 0) return best;
    bool used[2] = {false, false};
    for (auto e : boost::make_iterator_range(boost::out_edges(at, sam.graph()))) {
        const auto& ep = sam.edge(e);
        if (ep.behaviour == behaviour && ep.slot >= 0 && ep.slot < 2) used[ep.slot] = true;
    }
    return used[0] && !used[1] ? 1 : 0;
}

std::size_t make_bidirectional(Sam& sam) {
    struct Missing {
        NodeId from, to;
        int behaviour;
        std::optional<double> score, scale;
    };
    std::vector<Missing> missing;
    const auto& set = sam.behaviours();
    for (auto e : sam.edges()) {
        const auto u = sam.source(e), v = sam.target(e);
        if (u == v || sam.find_edge(v, u)) continue;
        const auto& ep = sam.edge(e);
        missing.push_back({v, u, set.contains(ep.behaviour) ? set.reverse(ep.behaviour) : ep.behaviour, ep.score, ep.scale});
    }
    std::set<std::string> ids;
    for (auto e : sam.edges()) ids.insert(sam.edge(e).id);
    std::size_t added = 0, next_id = sam.num_edges();
    for (const auto& m : missing) {
        if (sam.find_edge(m.from, m.to)) continue;
        EdgeProps p;
        p.behaviour = m.behaviour;
        p.slot = slot_towards(sam, m.from, m.to, m.behaviour);
        p.score = m.score;
        p.scale = m.scale;
        // Unique id even when the graph's ids are not e0..eN.
        do {
            p.id = "e" + std::to_string(next_id++);
        } while (!ids.insert(p.id).second);
        sam.add_edge(m.from, m.to, std::move(p));
        ++added;
    }
    return added;
}

Pieces pieces(const Sam& sam) {
    const auto& g = sam.graph();
    const std::size_t n = sam.num_nodes();
    DisjointSets<std::size_t> sets(n);
    for (auto e : boost::make_iterator_range(boost::edges(g))) sets.unite(boost::source(e, g), boost::target(e, g));
    Pieces p;
    std::vector<std::size_t> size(n, 0);
    for (std::size_t v = 0; v < n; ++v) ++size[sets.find(v)];
    for (std::size_t v = 0; v < n; ++v)
        if (size[v] > 0) {
            ++p.count;
            p.largest = std::max(p.largest, size[v]);
        }
    for (auto v : sam.nodes())
        if (sam.node(v).kind == NodeKind::destination && boost::out_degree(v, g) == 0 && boost::in_degree(v, g) == 0)
            ++p.lone_destinations;
    return p;
}

}  // namespace sam
