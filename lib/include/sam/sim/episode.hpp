// The ground-truth supervisor and the episode runner: drives a robot along a route under a
// policy (a localiser + planner, or the oracle), judging progress and failures against the
// world's truth SAM (SYSTEM.md section 5, docs/sim.md).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sam/graph/sam.hpp"
#include "sam/nav/frame.hpp"
#include "sam/sim/controller.hpp"
#include "sam/sim/robot.hpp"
#include "sam/sim/routes.hpp"
#include "sam/sim/sensor.hpp"
#include "sam/sim/world.hpp"

namespace sam::sim {

// The ground truth of one step. Only the oracle (and training-data collection) may read it.
struct Truth {
    Pose pose;
    int index = 0;              // route edge being traversed: route.nodes[index] -> nodes[index + 1]
    EdgeId edge{};              // route.edges[index]
    double distance = 0.0;      // m, robot to route.nodes[index + 1]
    bool near = false;          // distance <= EpisodeOptions::near_distance
    bool final_edge = false;    // index is the route's last edge
};

using Policy = std::function<nav::Command(const nav::Frame&, const Truth&)>;

struct EpisodeOptions {
    DepthConfig depth;
    RobotConfig robot;
    ControllerConfig controller;
    double near_distance = 1.5;       // m, Truth::near
    bool operator_corrects = true;    // teleport past controller failures (for the -HL metrics)
    double goal_distance = 2.5;       // m, a destination is reached / a stop succeeds within this
    double stuck_progress = 0.3;      // m of progress towards the next node ...
    double stuck_time = 20.0;         // ... required within this many seconds
    double time_factor = 3.0;         // time limit = factor * route length / max speed + slack
    double time_slack = 60.0;         // s
};

enum class FailureKind { none, behaviour, controller };
const char* to_string(FailureKind kind);

struct EpisodeResult {
    bool success_hl = false;        // success with controller failures forgiven
    bool success_nav = false;       // success with no failure at all
    int transited_hl = 0;           // route nodes transited (the start counts as transited)
    int transited_nav = 0;          // ... up to the first controller failure
    int route_nodes = 0;
    double pc_hl = 0.0;             // transited_hl / route_nodes
    double pc_nav = 0.0;
    FailureKind failure = FailureKind::none;  // what ended the episode (behaviour / time limit)
    std::string reason;                       // text of the ending failure, "" on success
    int controller_failures = 0;
    FailureKind first_failure = FailureKind::none;  // first failure of any kind
    std::string first_failure_reason;
    double first_controller_failure_t = -1.0;       // s, -1 = none
    int steps = 0;
    double sim_time = 0.0;          // s
    int collisions = 0;
    int commands = 0;               // command changes issued by the policy
    double distance = 0.0;          // m driven

    friend bool operator==(const EpisodeResult&, const EpisodeResult&) = default;
};

struct TraceStep {
    double t = 0.0;
    Pose pose;
    nav::Command command;
    nav::Command adopted;
    int index = 0;
    std::string event;              // "" or e.g. "transit 3", "controller failure: ...", "stop"
};

struct Trace {
    std::vector<TraceStep> steps;
    std::vector<Pose> failures;     // where each failure happened
};

// Runs one episode: the robot starts at the route's start destination facing route.nodes[1];
// one frame per 1 / depth.rate_hz seconds; the policy's command goes to a BehaviourController.
// Deterministic in seed (sensor noise, odometry noise): the same inputs give an identical result.
// Throws sam::Error when the route is not valid on truth (check_route) or a node lacks geo_x/y.
EpisodeResult run_episode(const SimWorld& world, const Sam& truth, const Route& route, const Policy& policy,
                          const EpisodeOptions& options, std::uint64_t seed, Trace* trace = nullptr);

// World position (geo_x, geo_y) of a truth node; throws sam::Error when it has none.
Vec2 node_position(const Sam& truth, NodeId v);

}  // namespace sam::sim
