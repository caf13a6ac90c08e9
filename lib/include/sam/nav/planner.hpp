// The planner of the online navigation (SYSTEM.md section 5): Dijkstra over a SAM from an
// edge pose (or a node) to a goal node, with plans that a robot can execute: at every node the
// next behaviour must exist in the heading slot in which the robot arrives there.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sam/graph/sam.hpp"

namespace sam::nav {

enum class Weight { length, hops };  // pixel length of each edge, or 1 per edge

Weight parse_weight(const std::string& text);  // "length" / "hops"; UsageError otherwise

// The heading slot in which a robot travelling along e arrives at its target: the opposite of
// the slot of the reverse edge (target -> source) when there is one (the two slots are the two
// opposite travel orientations through a node), else the slot whose go-forward heading points
// most nearly along e, else -1 (unknown: any slot will do).
int arrival_slot(const Sam& sam, EdgeId e);

// Whether a robot that arrived along `in` may continue along `out` (out starts where in ends):
// out's slot is the arrival slot (or it is unknown), or in ends at a destination (the robot
// turns round in a room or at a dead end).
bool can_follow(const Sam& sam, EdgeId in, EdgeId out);

struct Plan {
    std::vector<EdgeId> edges;   // in order; edges.front() is the start edge when planning from an edge
    double cost = 0.0;
};

struct PlanOptions {
    Weight weight = Weight::length;
    bool through_destinations = false;  // may a route pass through a destination on its way?
};

// Cheapest executable route from the edge pose `start` (the robot is on it, heading to its
// target) to `goal`; the plan starts with `start` itself. nullopt when no route exists.
// A plan whose goal is start's target is just {start}.
std::optional<Plan> plan_from_edge(const Sam& sam, EdgeId start, NodeId goal, const PlanOptions& options = {});

// Cheapest executable route from node `start` (any heading) to `goal`; empty plan when
// start == goal; nullopt when no route exists.
std::optional<Plan> plan_from_node(const Sam& sam, NodeId start, NodeId goal, const PlanOptions& options = {});

// Checks that consecutive plan edges join and that each may follow the one before; an empty
// string when the plan is executable, else what is wrong (for tests and --check).
std::string check_plan(const Sam& sam, const Plan& plan);

// Pixel length of an edge (at least 1e-6 so that weights stay positive).
double edge_length(const Sam& sam, EdgeId e);

}  // namespace sam::nav
