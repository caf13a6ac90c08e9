// Simulated depth sensor: a fan of range columns over the robot's field of view, with
// range-proportional noise and dropouts, rendered by ray casting the SimWorld.
#pragma once

#include <vector>

#include "sam/sim/world.hpp"
#include "sam/synth/random.hpp"

namespace sam::sim {

struct DepthConfig {
    int cameras = 3;
    int columns_per_camera = 64;
    double fov_deg = 140.0;        // whole field of view, centred on the heading
    double min_range = 0.3;        // m; nearer returns read min_range
    double max_range = 3.5;        // m; no return within range reads max_range
    double noise_coeff = 0.01;     // range noise sigma = noise_coeff * d^1.5 (m)
    double dropout_p = 0.02;       // probability that a column reads 0 (no return)
    double rate_hz = 5.0;

    int columns() const { return cameras * columns_per_camera; }
    // Bearing (rad, CCW+, relative to the heading) of column i: left (+fov/2) to right (-fov/2),
    // at column centres, evenly spaced.
    double column_angle(int i) const;
    std::vector<double> column_angles() const;
};

// Renders one depth vector (DepthConfig::columns() values, left to right) from pose (x, y, theta).
// Noise and dropouts draw from rng in a fixed order (two draws per column, always), so the same
// rng state gives the same frame on every platform. Values are 0 (dropout) or in [min, max].
std::vector<float> render_depth(const SimWorld& world, double x, double y, double theta, const DepthConfig& config,
                                synth::Rng& rng);

}  // namespace sam::sim
