// A crop of a SAM around an edge pose: what the Graph Localisation Network sees.
#pragma once

#include <vector>

#include "sam/graph/sam.hpp"

namespace sam::nav {

// Nodes and edges of a SAM near an edge, with their features as plain integers, in a stable
// order (nodes and edges sorted by their index in the SAM). Edge endpoints are indices into
// `nodes`.
struct Crop {
    std::vector<NodeId> nodes;
    std::vector<EdgeId> edges;
    std::vector<int> node_kind;     // 0 changepoint, 1 destination
    std::vector<int> edge_src;      // index into nodes
    std::vector<int> edge_dst;      // index into nodes
    std::vector<int> edge_behaviour;
    std::vector<int> edge_slot;
    int centre = -1;                // index into edges of the edge the crop was made around

    std::size_t num_nodes() const { return nodes.size(); }
    std::size_t num_edges() const { return edges.size(); }
    // Index of a SAM edge in the crop, or -1.
    int index_of(EdgeId e) const;
};

struct CropOptions {
    int successor_hops = 3;     // nodes reachable from the edge's target within this many hops
    int predecessor_hops = 2;   // nodes that reach the edge's source within this many hops
    int max_edges = 256;        // nearest edges (by hops) kept when the crop would be larger
};

// The crop around `centre`: the union of the two node neighbourhoods and every SAM edge
// between crop nodes. Deterministic.
Crop make_crop(const Sam& sam, EdgeId centre, const CropOptions& options = {});

}  // namespace sam::nav
