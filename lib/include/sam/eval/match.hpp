// One-to-one matching of predicted and annotated nodes by pixel distance (task (A) of
// SYSTEM.md section 4).
#pragma once

#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "sam/graph/sam.hpp"

namespace sam::eval {

struct Point {
    double x = 0.0;
    double y = 0.0;
};

struct PointMatching {
    std::vector<int> a_to_b;                 // -1 = unmatched
    std::vector<int> b_to_a;                 // -1 = unmatched
    std::vector<std::pair<int, int>> pairs;  // (a, b), in increasing a
    double total_distance = 0.0;             // sum over pairs
    std::size_t size() const { return pairs.size(); }
};

// The radius of a map type: 50 px for "satellite", 20 px for everything else (sketch,
// floorplan, unknown), as in the paper's protocol.
double default_radius(std::string_view map_type);

// One-to-one matching of two point sets in which only pairs closer than radius (strictly)
// count. Among all such matchings it has the most pairs, and among those the least total
// distance: the Hungarian algorithm runs on the distances with every pair at or beyond the
// radius costed higher than any sum of in-radius distances, and those pairs are then dropped,
// so a far pair never blocks a near one. The problem splits into the connected components of
// the "closer than radius" graph, which are solved separately (same result, much faster).
// Throws std::invalid_argument when radius is not positive and finite or a point is not finite.
PointMatching match_points(const std::vector<Point>& a, const std::vector<Point>& b, double radius);

// The matching of the nodes of one kind of pred to those of gt.
struct NodeMatching {
    std::vector<std::pair<NodeId, NodeId>> pairs;   // (pred node, gt node)
    std::vector<std::optional<NodeId>> pred_to_gt;  // indexed by pred NodeId; nodes of other kinds: empty
    std::vector<std::optional<NodeId>> gt_to_pred;  // indexed by gt NodeId
    std::size_t pred_count = 0;                     // pred nodes of the kind
    std::size_t gt_count = 0;                       // gt nodes of the kind
};

// match_points on the nodes of the given kind of both graphs.
NodeMatching match_nodes(const Sam& pred, const Sam& gt, NodeKind kind, double radius);

// Task (A): changepoints only.
inline NodeMatching match_changepoints(const Sam& pred, const Sam& gt, double radius) {
    return match_nodes(pred, gt, NodeKind::changepoint, radius);
}

}  // namespace sam::eval
