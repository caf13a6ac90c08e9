// Structural validation of a SAM: reports problems, never throws on a bad graph.
#pragma once

#include <string>
#include <vector>

#include "sam/graph/sam.hpp"

namespace sam {

enum class Severity { warning, error };

struct ValidationIssue {
    Severity severity = Severity::error;
    std::string code;     // stable machine-readable code, e.g. "duplicate-behaviour"
    std::string where;    // "node n3", "edge e7 (n3 -> n4)"
    std::string message;  // human-readable detail
    std::vector<std::string> nodes;  // ids of the nodes it concerns (an edge's: source, target)
    std::string edge;                // the edge's id, for edge issues
};

struct ValidationOptions {
    // Missing reverse edges / reverse edges with a behaviour other than the reversed one are
    // errors by default (SYSTEM.md: every edge is stored in both directions). The reference
    // data has a few inconsistent reverses, hence the switch.
    bool inconsistent_reverse_is_error = false;
    bool missing_reverse_is_error = true;
    bool check_image_bounds = true;   // only when the graph knows its image size
};

struct ValidationReport {
    std::vector<ValidationIssue> issues;
    std::size_t errors() const;
    std::size_t warnings() const;
    bool valid() const { return errors() == 0; }
    // One issue a line, then a summary line.
    std::string to_text() const;
};

// Whether a pixel position lies on an image of the graph's size: within half a pixel of its
// outermost pixel centres (the validator's "outside-image" rule; the editor refuses what it
// would report). True when the graph records no image size.
bool inside_image(const GraphProps& props, double x, double y);

// Checks: an empty graph (no nodes), duplicate behaviours within a node's heading slot, missing reverse edges and
// reverse edges with an inconsistent behaviour, empty or duplicate node/edge ids, self loops,
// behaviours outside the behaviour set, destinations with out-degree != 1, non-finite
// coordinates and scores, and nodes outside the image.
ValidationReport validate(const Sam& sam, const ValidationOptions& options = {});

}  // namespace sam
