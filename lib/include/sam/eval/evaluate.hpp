// Precision and recall of a predicted SAM against an annotated one: tasks (A) nodes, (B) edges
// ignoring behaviour, (C) edges with behaviour (SYSTEM.md section 4), with a per-node and
// per-edge diff that the drawing stage shows.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sam/eval/match.hpp"
#include "sam/graph/sam.hpp"

namespace sam::eval {

// How predicted edges find their annotated counterparts.
enum class EdgeMode {
    // The paper's protocol: edges predicted on the ANNOTATED node set. A predicted node stands
    // for the annotated node with the same id; a predicted edge whose endpoint ids are not in
    // the annotation cannot be a true positive.
    paper,
    // Edges carried through the node matching: pred u -> v counts for (B) when u and v are
    // matched to annotated u', v' and u' -> v' is annotated. Changepoints are matched as in
    // task (A); destinations are matched to destinations the same way (Hungarian, same radius)
    // but separately, since users give destinations and they are not scored by (A).
    end_to_end,
};

const char* to_string(EdgeMode mode);  // "paper" / "end-to-end"
std::optional<EdgeMode> parse_edge_mode(const std::string& text);

// Counts of one task. When a denominator is 0 the ratio is 1 if the other count is 0 too
// (nothing to find and nothing claimed: perfect) and 0 otherwise, so an empty prediction
// never passes a precision gate and no ratio is ever NaN.
struct Counts {
    std::size_t tp = 0;         // true positives
    std::size_t predicted = 0;  // precision denominator
    std::size_t annotated = 0;  // recall denominator
    double precision() const;
    double recall() const;
    double f1() const;  // harmonic mean; 0 when precision + recall is 0
    Counts& operator+=(const Counts& o);
    friend bool operator==(const Counts&, const Counts&) = default;
};

struct TaskCounts {
    Counts nodes;         // (A) changepoints
    Counts edges;         // (B) directed (src, dst)
    Counts behaviours;    // (C) directed (src, dst, behaviour)
    Counts destinations;  // destinations matched by position (reported, not a task of the paper)
    TaskCounts& operator+=(const TaskCounts& o);
    friend bool operator==(const TaskCounts&, const TaskCounts&) = default;
};

enum class DiffStatus {
    matched,          // node: has a partner; edge: partner with the same behaviour
    missed,           // annotated, no prediction
    spurious,         // predicted, no annotation
    wrong_behaviour,  // edge with a partner whose behaviour differs (counts for (B), not (C))
};
const char* to_string(DiffStatus status);

struct NodeDiff {
    DiffStatus status = DiffStatus::missed;
    std::optional<NodeId> other;  // the partner in the other graph
    double distance = 0.0;        // pixel distance to the partner
};

struct EdgeDiff {
    EdgeId edge{};                // in its own graph
    DiffStatus status = DiffStatus::missed;
    std::optional<EdgeId> other;  // the partner in the other graph
};

// What matched what. Node vectors are indexed by NodeId; edge vectors follow Sam::edges()
// order of their graph. Descriptors refer to the graphs given to evaluate(), which must
// outlive the diff's use.
struct SamDiff {
    std::vector<NodeDiff> pred_nodes;  // matched | spurious
    std::vector<NodeDiff> gt_nodes;    // matched | missed
    std::vector<EdgeDiff> pred_edges;  // matched | wrong_behaviour | spurious
    std::vector<EdgeDiff> gt_edges;    // matched | wrong_behaviour | missed
};

struct EvalOptions {
    EdgeMode edge_mode = EdgeMode::end_to_end;
    std::optional<double> radius;  // default: default_radius(gt map type, else pred's)
};

struct MapEvaluation {
    TaskCounts counts;
    SamDiff diff;
    double radius = 0.0;             // the radius used
    std::string map_type;            // the map type the radius came from ("" = unknown)
    EdgeMode edge_mode = EdgeMode::end_to_end;
    std::vector<std::string> notes;  // things a user should know (unknown map type, ids not found, ...)
};

// Scores pred against gt. Node kinds are kept apart: (A) matches changepoints only; (B) and
// (C) count every edge of both graphs (destination edges included). A predicted edge and an
// annotated edge pair up when their endpoints correspond (EdgeMode) and, for (C), their
// behaviour names agree (behaviours are compared by name, so the two graphs' behaviour sets may
// order them differently). Each annotated edge pairs with at most one predicted edge.
// Throws std::invalid_argument for a bad radius or non-finite node positions.
MapEvaluation evaluate(const Sam& pred, const Sam& gt, const EvalOptions& options = {});

}  // namespace sam::eval
