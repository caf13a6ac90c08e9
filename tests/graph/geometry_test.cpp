#include "sam/graph/geometry.hpp"

#include <gtest/gtest.h>

namespace sam {
namespace {

TEST(GeometryTest, TurnAngleIsCounterClockwiseInUprightView) {
    // Going right (+x), then up in the image (-y, which is up in the upright view): a left turn.
    EXPECT_NEAR(turn_angle_deg(0, 0, 10, 0, 10, -10), 90.0, 1e-9);
    EXPECT_NEAR(turn_angle_deg(0, 0, 10, 0, 10, 10), -90.0, 1e-9);
    EXPECT_NEAR(turn_angle_deg(0, 0, 10, 0, 20, 0), 0.0, 1e-9);
    EXPECT_NEAR(turn_angle_deg(0, 0, 10, 0, 0, 0), 180.0, 1e-9);
}

TEST(GeometryTest, BehaviourFromTurn) {
    const auto set = BehaviourSet::decision();
    EXPECT_EQ(behaviour_from_turn(set, 90), 0);
    EXPECT_EQ(behaviour_from_turn(set, 10), 1);
    EXPECT_EQ(behaviour_from_turn(set, -45), 2);
    EXPECT_EQ(behaviour_from_turn(BehaviourSet::from_spec("a:a"), 90), -1);
}

}  // namespace
}  // namespace sam
