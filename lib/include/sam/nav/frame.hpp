// What the robot-side runtime consumes and produces: depth frames in, behaviour commands out.
// Shared by the runtime (sam/nav/runtime.hpp), the simulator (sam/sim) and the GLN.
#pragma once

#include <string>
#include <vector>

namespace sam::nav {

// One observation. depth holds the range (metres) of each image column of the robot's depth
// cameras, left to right across the whole field of view (the simulator: 3 cameras x 64
// columns over 140 degrees); 0 marks a dropout (no return). Odometry is cumulative since the
// start: distance driven (m) and yaw (rad, counter-clockwise positive).
struct Frame {
    double t = 0.0;              // seconds
    std::vector<float> depth;
    double odom_distance = 0.0;
    double odom_yaw = 0.0;
};

// A command to the behaviour controller.
struct Command {
    enum class Kind { behaviour, stop };
    Kind kind = Kind::stop;
    int behaviour = -1;  // index into the SAM's behaviour set when kind == behaviour

    static Command stop() { return {}; }
    static Command of(int b) { return {Kind::behaviour, b}; }
    friend bool operator==(const Command&, const Command&) = default;
};

}  // namespace sam::nav
