// From phi_edge's per-node assignments to a SAM: decoding, the multi-scale merge and the
// post-processing (bidirectional edges, structural constraint).
#pragma once

#include <cstddef>
#include <vector>

#include <torch/torch.h>

#include "sam/edges/neighbours.hpp"
#include "sam/graph/sam.hpp"

namespace sam::edges {

// One predicted out-edge of a node.
struct CandidateEdge {
    int src = -1;
    int dst = -1;
    int behaviour = 0;
    int slot = 0;
    double score = 0.0;   // assignment probability
    double scale = 0.0;   // window (map px) of the network that found it
    double length = 0.0;  // pixel distance src -> dst
};

// Class n of the score matrix is behaviour n % num_behaviours in slot n / num_behaviours.
inline int class_of(int behaviour, int slot, int num_behaviours) { return slot * num_behaviours + behaviour; }

// The out-edges of `src` from its soft assignment (K+1, N+1) (dustbins last): every entry of
// a real neighbour row and class column with probability > threshold. The Sinkhorn marginals
// make at most one entry per row and per column exceed 0.5.
std::vector<CandidateEdge> decode_assignment(const torch::Tensor& assignment, const std::vector<Neighbour>& nbrs,
                                             const std::vector<NodePoint>& nodes, int src, int num_behaviours,
                                             double threshold, double scale);

// The travel heading at src (image coordinates, unit) that an edge of behaviour b implies
// (go-forward: along the edge; turn-left: the edge points 90 degrees counter-clockwise of it
// on screen; turn-right: clockwise). Zero vector for behaviours of other names.
struct Vec2 {
    double x = 0.0, y = 0.0;
};
Vec2 implied_heading(const BehaviourSet& set, const CandidateEdge& e, const std::vector<NodePoint>& nodes);

struct MergeStats {
    std::vector<std::size_t> candidates;  // per scale, before the merge
    std::vector<std::size_t> kept;        // per scale, after the merge
    std::size_t slot_swaps = 0;           // scale outputs whose heading slots were relabelled
};

// Merges the per-scale edges (scales[i] = all candidates of one network). Heading slots of
// different networks are arbitrary labels of the two orientations through a node, so each
// scale's slots at a node are first relabelled to agree with the headings of the smaller scales'
// edges there (two slots only). Then, per node, candidates are taken shortest first (ties: higher
// score) and kept while their (slot, behaviour) is free and their destination is not yet linked.
std::vector<CandidateEdge> merge_scales(const std::vector<std::vector<CandidateEdge>>& scales,
                                        const std::vector<NodePoint>& nodes, const BehaviourSet& set,
                                        MergeStats* stats = nullptr);

// Removes, at every node and heading slot, all but the highest-scoring out-edge of each
// behaviour (ties: the earlier edge). Returns the number removed.
std::size_t enforce_structural_constraint(Sam& sam);

// Keeps only the highest-scoring out-edge of every destination (out-degree 1). Returns the
// number removed.
std::size_t enforce_destination_degree(Sam& sam);

// Gives every edge u -> v without a reverse v -> u its reverse in v's heading slot towards u
// when the reversed behaviour is free there; otherwise removes it when drop is set or the
// edge touches a destination. Returns the number removed.
std::size_t drop_unpaired_edges(Sam& sam, bool drop = true);

struct AssembleStats {
    std::size_t predicted = 0;     // edges from the merge
    std::size_t reverse_added = 0; // by make_bidirectional
    std::size_t removed = 0;       // by the structural constraint and the destination out-degree
    std::size_t unpaired_removed = 0;  // edges whose reverse the constraint removed
};

// Replaces sam's edges by `edges` (node indices = vertex indices), makes the graph
// bidirectional (missing reverse edges with the reversed behaviour), enforces the
// structural constraint and the destinations' out-degree of 1, then drops edges left without
// a reverse, so that the result passes sam::validate (but for destinations with no edge).
AssembleStats assemble(Sam& sam, const std::vector<CandidateEdge>& edges);

}  // namespace sam::edges
