// The oracle policy ("oracle localisation" row of Table II): commands from the ground truth,
// so that episodes measure the behaviour controller alone.
#pragma once

#include "sam/sim/episode.hpp"

namespace sam::sim {

struct OracleOptions {
    double stop_distance = 1.0;   // m, stop when this near the final goal ...
    double stop_passed = 0.25;    // ... or, within EpisodeOptions::goal_distance, once the
                                  //     distance has grown this much above its minimum
    double goal_distance = 2.5;
    double hold_yaw_deg = 50.0;   // a turn command is held until odometry yaw has changed this much
    double hold_distance = 4.0;   // ... or this many metres have been driven since it was issued
};

// The switching rule of the runtime (nav::Navigator, lib/src/nav/sls.cpp), with perfect
// changepoint detection: the behaviour of route edge i while on it; the behaviour of edge i+1
// once `near` the end of edge i (the plan index never moves back) -- except that a turn command,
// once issued, is held until the odometry yaw (Frame::odom_yaw, not the true heading) has changed
// by >= hold_yaw_deg since it was first issued, or hold_distance metres have been driven since
// then; then the behaviour due is issued. On the final edge it stops near the goal (within
// stop_distance; or within goal_distance once the distance has grown stop_passed above its
// minimum, or the robot has stood still for 3 s). The policy keeps state: make one per episode.
Policy make_oracle(const Sam& truth, const Route& route, const OracleOptions& options = {});

}  // namespace sam::sim
