#include "sam/nav/crop.hpp"

#include <algorithm>
#include <deque>
#include <map>
#include <set>

namespace sam::nav {

int Crop::index_of(EdgeId e) const {
    for (std::size_t i = 0; i < edges.size(); ++i)
        if (edges[i] == e) return static_cast<int>(i);
    return -1;
}

namespace {

// Hop distances from `from` following out-edges (forward) or in-edges (backward), up to limit.
void bfs(const Sam& sam, NodeId from, int limit, bool forward, std::map<NodeId, int>& hops) {
    const auto& g = sam.graph();
    std::map<NodeId, int> seen{{from, 0}};
    std::deque<NodeId> queue{from};
    while (!queue.empty()) {
        const NodeId v = queue.front();
        queue.pop_front();
        const int d = seen[v];
        if (d == limit) continue;
        auto visit = [&](NodeId w) {
            if (seen.emplace(w, d + 1).second) queue.push_back(w);
        };
        if (forward) {
            for (auto e : boost::make_iterator_range(boost::out_edges(v, g))) visit(boost::target(e, g));
        } else {
            for (auto e : boost::make_iterator_range(boost::in_edges(v, g))) visit(boost::source(e, g));
        }
    }
    for (const auto& [v, d] : seen) {
        auto it = hops.find(v);
        if (it == hops.end() || d < it->second) hops[v] = d;
    }
}

}  // namespace

Crop make_crop(const Sam& sam, EdgeId centre, const CropOptions& options) {
    const NodeId u = sam.source(centre), v = sam.target(centre);
    std::map<NodeId, int> hops;
    bfs(sam, v, std::max(0, options.successor_hops), true, hops);
    bfs(sam, u, std::max(0, options.predecessor_hops), false, hops);
    hops[u] = 0;
    hops[v] = 0;

    // Every edge between crop nodes, nearest first when the crop must be cut.
    struct Candidate {
        int distance;
        std::size_t order;
        EdgeId e;
    };
    std::vector<Candidate> candidates;
    const auto all = sam.edges();
    for (std::size_t i = 0; i < all.size(); ++i) {
        const auto e = all[i];
        auto a = hops.find(sam.source(e)), b = hops.find(sam.target(e));
        if (a == hops.end() || b == hops.end()) continue;
        candidates.push_back({e == centre ? -1 : std::max(a->second, b->second), i, e});
    }
    if (options.max_edges > 0 && candidates.size() > static_cast<std::size_t>(options.max_edges)) {
        std::stable_sort(candidates.begin(), candidates.end(),
                         [](const Candidate& x, const Candidate& y) { return x.distance < y.distance; });
        candidates.resize(static_cast<std::size_t>(options.max_edges));
        std::sort(candidates.begin(), candidates.end(),
                  [](const Candidate& x, const Candidate& y) { return x.order < y.order; });
    }

    Crop crop;
    std::set<NodeId> nodes{u, v};
    for (const auto& c : candidates) {
        nodes.insert(sam.source(c.e));
        nodes.insert(sam.target(c.e));
    }
    std::map<NodeId, int> index;
    for (NodeId n : nodes) {
        index[n] = static_cast<int>(crop.nodes.size());
        crop.nodes.push_back(n);
        crop.node_kind.push_back(sam.node(n).kind == NodeKind::destination ? 1 : 0);
    }
    for (const auto& c : candidates) {
        if (c.e == centre) crop.centre = static_cast<int>(crop.edges.size());
        crop.edges.push_back(c.e);
        crop.edge_src.push_back(index[sam.source(c.e)]);
        crop.edge_dst.push_back(index[sam.target(c.e)]);
        crop.edge_behaviour.push_back(sam.edge(c.e).behaviour);
        crop.edge_slot.push_back(sam.edge(c.e).slot);
    }
    return crop;
}

}  // namespace sam::nav
