// A unicycle robot (disc) driving on a SimWorld, with wall collisions and odometry.
#pragma once

#include "sam/sim/world.hpp"
#include "sam/synth/random.hpp"

namespace sam::sim {

struct Pose {
    double x = 0.0, y = 0.0;   // world metres
    double theta = 0.0;        // heading, rad, CCW from east
    friend bool operator==(const Pose&, const Pose&) = default;
};

struct RobotConfig {
    double radius = 0.3;          // m
    double max_speed = 0.8;       // m/s
    double max_turn_rate = 1.2;   // rad/s
    double substep = 0.05;        // s, integration step
    double odom_noise = 0.0;      // relative sigma of odometry distance and yaw increments
};

class Robot {
public:
    Robot(const RobotConfig& config, const Pose& start, std::uint64_t seed);

    // Drives (v, omega), clamped to the limits, for dt seconds in substeps. A substep whose
    // translation would bring the disc nearer a wall than its radius is slid along the wall
    // (the component that keeps the clearance) or cancelled, and counts as one collision.
    // Rotation is always possible (a disc). Moves that increase the clearance are always
    // allowed, so a robot placed too near a wall can leave it.
    void drive(const SimWorld& world, double v, double omega, double dt);
    // Moves the robot (operator correction); odometry is not changed.
    void teleport(const Pose& pose) { m_pose = pose; }

    const Pose& pose() const { return m_pose; }
    double odom_distance() const { return m_odom_distance; }
    double odom_yaw() const { return m_odom_yaw; }
    int collisions() const { return m_collisions; }
    double distance_driven() const { return m_driven; }
    const RobotConfig& config() const { return m_config; }

private:
    bool allowed(const SimWorld& world, double x, double y) const;

    RobotConfig m_config;
    Pose m_pose;
    synth::Rng m_rng;
    double m_odom_distance = 0.0, m_odom_yaw = 0.0, m_driven = 0.0;
    int m_collisions = 0;
};

}  // namespace sam::sim
