#include "sam/graph/geometry.hpp"

#include <cmath>
#include <numbers>

namespace sam {

double turn_angle_deg(double ax, double ay, double bx, double by, double cx, double cy) {
    // Flip y so that the angle is measured in the upright view (y up): CCW positive.
    const double ux = bx - ax, uy = -(by - ay);
    const double vx = cx - bx, vy = -(cy - by);
    const double cross = ux * vy - uy * vx;
    const double dot = ux * vx + uy * vy;
    double deg = std::atan2(cross, dot) * 180.0 / std::numbers::pi;
    if (deg <= -180.0) deg += 360.0;
    return deg;
}

int behaviour_from_turn(const BehaviourSet& set, double turn_deg, double threshold_deg) {
    const int left = set.index_of("turn-left");
    const int fwd = set.index_of("go-forward");
    const int right = set.index_of("turn-right");
    if (left < 0 || fwd < 0 || right < 0) return -1;
    if (turn_deg > threshold_deg) return left;
    if (turn_deg < -threshold_deg) return right;
    return fwd;
}

}  // namespace sam

namespace sam {

std::optional<Heading> slot_heading(const Sam& sam, NodeId v, int slot, int forward, int other_slot) {
    const auto& g = sam.graph();
    auto unit = [](double dx, double dy) -> std::optional<Heading> {
        const double n = std::hypot(dx, dy);
        if (n <= 0) return std::nullopt;
        return Heading{dx / n, dy / n};
    };
    const auto& n = sam.node(v);
    for (auto e : boost::make_iterator_range(boost::out_edges(v, g))) {
        const auto& ep = sam.edge(e);
        if (ep.slot == slot && ep.behaviour == forward) {
            const auto& t = sam.node(sam.target(e));
            return unit(t.x - n.x, t.y - n.y);
        }
    }
    for (auto e : boost::make_iterator_range(boost::out_edges(v, g))) {
        const auto& ep = sam.edge(e);
        if (ep.slot == other_slot && ep.behaviour == forward) {
            const auto& t = sam.node(sam.target(e));
            return unit(n.x - t.x, n.y - t.y);
        }
    }
    return std::nullopt;
}

}  // namespace sam
