#include "sam/synth/transform.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sam::synth {

namespace {

double interp(const std::vector<double>& k, const std::vector<double>& v, double x) {
    if (k.size() < 2) return x;
    std::size_t i = 0;
    while (i + 2 < k.size() && x > k[i + 1]) ++i;
    const double t = (x - k[i]) / (k[i + 1] - k[i]);
    return v[i] + t * (v[i + 1] - v[i]);
}

void random_stretch(Rng& rng, double extent, double max_stretch, std::vector<double>& knots, std::vector<double>& values) {
    const int n = rng.integer(2, 5);
    knots.clear();
    values.clear();
    std::vector<double> slopes;
    double total = 0;
    for (int i = 0; i < n; ++i) {
        const double s = std::exp(rng.uniform(-std::log(max_stretch), std::log(max_stretch)));
        slopes.push_back(s);
        total += s;
    }
    // Equal-length pieces in the world, lengths in the sketch proportional to the slopes,
    // renormalised so that the whole extent keeps its length.
    knots.push_back(0);
    values.push_back(0);
    for (int i = 0; i < n; ++i) {
        knots.push_back(extent * (i + 1) / n);
        values.push_back(values.back() + extent * slopes[static_cast<std::size_t>(i)] / total);
    }
}

}  // namespace

Vec2 Warp::apply(const Vec2& p) const {
    Vec2 q(interp(knots_x, values_x, p.x()), interp(knots_y, values_y, p.y()));
    for (const auto& w : waves) q += w.amplitude * std::sin(w.frequency.dot(p) + w.phase);
    return q;
}

Warp Warp::random(Rng& rng, double w, double h, double max_stretch, double max_shear) {
    Warp warp;
    random_stretch(rng, w, max_stretch, warp.knots_x, warp.values_x);
    random_stretch(rng, h, max_stretch, warp.knots_y, warp.values_y);
    const double ext = std::max(w, h);
    for (int i = 0; i < 2; ++i) {
        Wave wave;
        const double lambda = ext * rng.uniform(0.8, 2.0);
        const double fa = rng.uniform(0, 2 * std::numbers::pi);
        const double f = 2 * std::numbers::pi / lambda;
        wave.frequency = Vec2(std::cos(fa), std::sin(fa)) * f;
        const double aa = rng.uniform(0, 2 * std::numbers::pi);
        // |grad| = |amplitude| * |frequency|; half the budget per wave.
        const double amp = rng.uniform(0.3, 1.0) * (max_shear / 2) / f;
        wave.amplitude = Vec2(std::cos(aa), std::sin(aa)) * amp;
        wave.phase = rng.uniform(0, 2 * std::numbers::pi);
        warp.waves.push_back(wave);
    }
    return warp;
}

Transform::Transform(Warp warp, double rotation_rad, double scale, Vec2 rotated_min, double rotated_max_y, Vec2 margin)
    : m_warp(std::move(warp)), m_rotation(rotation_rad), m_cos(std::cos(rotation_rad)), m_sin(std::sin(rotation_rad)),
      m_scale(scale), m_min(rotated_min), m_max_y(rotated_max_y), m_margin(margin) {}

Transform Transform::fit(const std::vector<Vec2>& points, Warp warp, double rotation_rad, int long_side, int margin,
                         int min_short_side, int& width, int& height) {
    Transform probe(warp, rotation_rad, 1.0, {0, 0}, 0.0, {0, 0});
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const auto& p : points) {
        Vec2 q = probe.m_warp.apply(p);
        q = Vec2(probe.m_cos * q.x() - probe.m_sin * q.y(), probe.m_sin * q.x() + probe.m_cos * q.y());
        x0 = std::min(x0, q.x()); y0 = std::min(y0, q.y());
        x1 = std::max(x1, q.x()); y1 = std::max(y1, q.y());
    }
    const double bw = std::max(1e-6, x1 - x0), bh = std::max(1e-6, y1 - y0);
    const double s = (long_side - 2.0 * margin) / std::max(bw, bh);
    width = static_cast<int>(std::ceil(bw * s)) + 2 * margin;
    height = static_cast<int>(std::ceil(bh * s)) + 2 * margin;
    if (width < height) width = std::max(width, min_short_side);
    else height = std::max(height, min_short_side);
    const Vec2 m((width - bw * s) / 2, (height - bh * s) / 2);
    return Transform(std::move(warp), rotation_rad, s, {x0, y0}, y1, m);
}

Transform Transform::north_up(double scale, double world_height) {
    return Transform(Warp{}, 0.0, scale, {0, 0}, world_height, {0, 0});
}

Vec2 Transform::to_pixel(const Vec2& world) const {
    Vec2 q = m_warp.empty() ? world : m_warp.apply(world);
    q = Vec2(m_cos * q.x() - m_sin * q.y(), m_sin * q.x() + m_cos * q.y());
    return {(q.x() - m_min.x()) * m_scale + m_margin.x(), (m_max_y - q.y()) * m_scale + m_margin.y()};
}

Vec2 Transform::direction(const Vec2& p, const Vec2& dir) const {
    const double eps = 0.01;
    return (to_pixel(p + eps * dir) - to_pixel(p - eps * dir)) / (2 * eps);
}

}  // namespace sam::synth
