// Random navigation routes on a world's truth SAM, by difficulty (SYSTEM.md section 5: Easy 2-3
// changepoints transited, Medium 4-5, Hard 6-10).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sam/graph/sam.hpp"

namespace sam::sim {

enum class Difficulty { easy, medium, hard };

const char* to_string(Difficulty d);
// "easy" / "medium" / "hard"; UsageError otherwise.
Difficulty parse_difficulty(const std::string& text);
// Inclusive range of changepoints transited.
std::pair<int, int> changepoint_range(Difficulty d);

struct Route {
    std::vector<NodeId> nodes;   // nodes.front() = start destination, nodes.back() = final goal
    std::vector<EdgeId> edges;   // edges[i] = nodes[i] -> nodes[i+1]
    std::vector<NodeId> goals;   // in order: waypoint(s), then the final goal
    std::string difficulty;      // "easy" / "medium" / "hard"
    bool circuit = false;        // ends where it started, by way of a waypoint changepoint

    // Changepoints transited: the route's nodes between its two ends.
    int changepoints() const { return nodes.size() < 2 ? 0 : static_cast<int>(nodes.size()) - 2; }
};

// A random executable route of difficulty d (deterministic in seed), or nullopt when the SAM has
// none. Routes start and end at destinations and pass through no other destination (plans of
// sam::nav::plan_from_node / plan_from_edge, by length). Easy / medium: the shortest route
// between two destinations whose changepoint count is in range. Hard: preferably a circuit from
// a destination to a waypoint changepoint and back to the same destination (possible only round
// a loop, since a robot cannot turn round at a changepoint); without one, a 6-10 changepoint
// route between two destinations.
std::optional<Route> make_route(const Sam& truth, Difficulty d, std::uint64_t seed);

// `count` routes (distinct where the SAM has enough), deterministic in seed; fewer when the SAM
// has none of that difficulty.
std::vector<Route> make_routes(const Sam& truth, Difficulty d, int count, std::uint64_t seed);

// "" when the route is consistent (edges join its nodes, the plan is executable, ends are
// destinations, no destination inside, last goal = last node), else what is wrong.
std::string check_route(const Sam& truth, const Route& route);

}  // namespace sam::sim
