// Geometry helpers on SAM nodes, in image coordinates (x right, y down).
#pragma once

#include "sam/graph/sam.hpp"

namespace sam {

// Signed turn angle in degrees, in (-180, 180], of the path a -> b -> c as seen in the
// upright image: positive = counter-clockwise = a left turn.
double turn_angle_deg(double ax, double ay, double bx, double by, double cx, double cy);

// The behaviour of the DECISION set the geometry of an edge src -> dst implies, given the
// direction the robot travels in at src (dir_x, dir_y): -1 if the set is not DECISION-like.
// Turns of more than threshold_deg left/right count as turns.
int behaviour_from_turn(const BehaviourSet& set, double turn_deg, double threshold_deg = 30.0);

}  // namespace sam

#include <optional>

namespace sam {

struct Heading {
    double dx = 0.0;  // unit vector, image coordinates
    double dy = 0.0;
};

// The travel direction of heading slot `slot` at node v, as the geometry of the graph implies
// it: the direction of the slot's go-forward out-edge, else the opposite of the other slot's
// go-forward out-edge (the two slots are opposite orientations), else nullopt. `forward` is the
// index of the go-forward behaviour and `other_slot` the opposite slot.
std::optional<Heading> slot_heading(const Sam& sam, NodeId v, int slot, int forward, int other_slot);

}  // namespace sam
