#include "sam/sim/sensor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sam::sim {

double DepthConfig::column_angle(int i) const {
    const double fov = fov_deg * std::numbers::pi / 180.0;
    return fov / 2 - fov * (i + 0.5) / columns();
}

std::vector<double> DepthConfig::column_angles() const {
    std::vector<double> a(static_cast<std::size_t>(columns()));
    for (int i = 0; i < columns(); ++i) a[static_cast<std::size_t>(i)] = column_angle(i);
    return a;
}

std::vector<float> render_depth(const SimWorld& world, double x, double y, double theta, const DepthConfig& config,
                                synth::Rng& rng) {
    const int n = config.columns();
    std::vector<float> depth(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        const double d = world.raycast(x, y, theta + config.column_angle(i), config.max_range);
        // Draw both variates every column so that the stream does not depend on the scene.
        const double u = rng.uniform();
        const double z = rng.normal();
        double r = d + config.noise_coeff * std::pow(d, 1.5) * z;
        r = std::clamp(r, config.min_range, config.max_range);
        if (d >= config.max_range) r = config.max_range;  // no return stays "no return", not noisy
        depth[static_cast<std::size_t>(i)] = u < config.dropout_p ? 0.0f : static_cast<float>(r);
    }
    return depth;
}

}  // namespace sam::sim
