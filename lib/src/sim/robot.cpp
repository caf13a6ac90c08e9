#include "sam/sim/robot.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sam::sim {

Robot::Robot(const RobotConfig& config, const Pose& start, std::uint64_t seed)
    : m_config(config), m_pose(start), m_rng(synth::Rng::mix(seed, 7)) {}

bool Robot::allowed(const SimWorld& world, double x, double y) const {
    const double c = world.clearance(x, y);
    return c >= m_config.radius || c > world.clearance(m_pose.x, m_pose.y) + 1e-9;
}

void Robot::drive(const SimWorld& world, double v, double omega, double dt) {
    v = std::clamp(v, -m_config.max_speed, m_config.max_speed);
    omega = std::clamp(omega, -m_config.max_turn_rate, m_config.max_turn_rate);
    const int steps = std::max(1, static_cast<int>(std::lround(dt / m_config.substep)));
    const double h = dt / steps;
    for (int s = 0; s < steps; ++s) {
        const double th = m_pose.theta + 0.5 * omega * h;  // midpoint heading
        const double dx = v * h * std::cos(th), dy = v * h * std::sin(th);
        double mx = dx, my = dy;
        if (v != 0.0 && !allowed(world, m_pose.x + dx, m_pose.y + dy)) {
            ++m_collisions;
            // Slide: keep whichever axis-aligned component is still allowed (the larger first).
            const bool x_first = std::abs(dx) >= std::abs(dy);
            const double ax = x_first ? dx : 0.0, ay = x_first ? 0.0 : dy;
            const double bx = x_first ? 0.0 : dx, by = x_first ? dy : 0.0;
            if (allowed(world, m_pose.x + ax, m_pose.y + ay)) {
                mx = ax, my = ay;
            } else if (allowed(world, m_pose.x + bx, m_pose.y + by)) {
                mx = bx, my = by;
            } else {
                mx = my = 0.0;
            }
        }
        m_pose.x += mx;
        m_pose.y += my;
        m_pose.theta = std::remainder(m_pose.theta + omega * h, 2 * std::numbers::pi);
        const double moved = std::hypot(mx, my);
        m_driven += moved;
        double dd = moved, dyaw = omega * h;
        if (m_config.odom_noise > 0) {
            dd *= 1.0 + m_config.odom_noise * m_rng.normal();
            dyaw *= 1.0 + m_config.odom_noise * m_rng.normal();
        }
        m_odom_distance += dd;
        m_odom_yaw += dyaw;
    }
}

}  // namespace sam::sim
