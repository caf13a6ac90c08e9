// The map from world metres to a rendering's pixels: a similarity (scale, rotation, y flip,
// offset) after an optional smooth non-metric warp (hand-drawn sketches).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "sam/synth/random.hpp"
#include "sam/synth/world.hpp"

namespace sam::synth {

// A smooth, orientation-preserving warp of the plane: per-axis monotone piecewise-linear
// stretches (corridors out of proportion) plus two long-wavelength sinusoidal displacements
// (straight lines bend gently). Identity when empty.
struct Warp {
    std::vector<double> knots_x, values_x;  // monotone increasing
    std::vector<double> knots_y, values_y;
    struct Wave {
        Vec2 amplitude{0, 0};  // metres
        Vec2 frequency{0, 0};  // radians per metre
        double phase = 0;
    };
    std::vector<Wave> waves;

    bool empty() const { return knots_x.empty() && waves.empty(); }
    Vec2 apply(const Vec2& p) const;

    // A random sketch warp for an extent of w x h metres: axis stretch slopes within
    // [1/max_stretch, max_stretch] (renormalised to keep the extent), waves with a maximum
    // displacement gradient below max_shear so that the warp stays invertible.
    static Warp random(Rng& rng, double w, double h, double max_stretch = 1.5, double max_shear = 0.35);
};

class Transform {
public:
    Transform() = default;

    // px = scale * rot(warp(p)) shifted so that (min_x, max_y) of the rotated warped extent
    // lands on (margin_x, margin_y), with y flipped (image rows grow downwards).
    Transform(Warp warp, double rotation_rad, double scale, Vec2 rotated_min, double rotated_max_y,
              Vec2 margin);

    // Fits a transform so that the points (after warp and rotation) fill an image whose longer
    // side is long_side px including the margin; returns the image size in width/height.
    static Transform fit(const std::vector<Vec2>& points, Warp warp, double rotation_rad, int long_side,
                         int margin, int min_short_side, int& width, int& height);
    // Fixed scale, no warp, no rotation: world (0, 0) -> pixel (0, height_px), i.e. the world
    // extent maps onto the image exactly (satellite).
    static Transform north_up(double scale, double world_height);

    Vec2 to_pixel(const Vec2& world) const;
    // Pixel displacement of a small world step dir at p (numerical derivative).
    Vec2 direction(const Vec2& p, const Vec2& dir) const;
    bool warped() const { return !m_warp.empty(); }
    bool rotated() const { return m_rotation != 0.0; }
    double scale() const { return m_scale; }
    double rotation() const { return m_rotation; }

private:
    Warp m_warp;
    double m_rotation = 0.0;
    double m_cos = 1.0, m_sin = 0.0;
    double m_scale = 1.0;
    Vec2 m_min{0, 0};
    double m_max_y = 0.0;
    Vec2 m_margin{0, 0};
};

}  // namespace sam::synth
