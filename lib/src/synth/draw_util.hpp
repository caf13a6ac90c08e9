// Internal: hand-drawn strokes, hatching and text helpers shared by the renderers.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sam/synth/random.hpp"
#include "sam/synth/world.hpp"

namespace sam::synth::draw {

struct PenStyle {
    double thickness = 3.0;       // mean stroke width, px
    double thickness_jitter = 1;  // +- per chunk
    double wobble = 1.0;          // low-frequency sideways wander, px
    cv::Scalar colour{30, 30, 30};
};

// A wobbly stroke along pixel polyline pts, as a pen would draw it.
void stroke(cv::Mat& img, const std::vector<Vec2>& pts, bool closed, const PenStyle& pen, Rng& rng);

// Parallel hatch lines over the pixels where mask (8UC1, same size as img) is set, inside
// the bounding rectangle roi.
void hatch(cv::Mat& img, const cv::Mat& mask, const cv::Rect& roi, double angle_rad, double spacing,
           const PenStyle& pen, Rng& rng);

// Ink of colour over img (8UC3) by its coverage (8UC1, same size, 0-255), so that anti-aliased
// edges stay soft.
void blend(cv::Mat& img, const cv::Mat& coverage, const cv::Scalar& colour);

// A zigzag squiggle from a to b with teeth pointing to side `out` (unit, px).
void squiggle(cv::Mat& img, const Vec2& a, const Vec2& b, const Vec2& out, double amplitude, const PenStyle& pen, Rng& rng);

// Text centred at c, scaled to fit max_width px (font scale clamped to [min_scale, max_scale]).
void centred_text(cv::Mat& img, const std::string& text, const Vec2& c, double max_width, int font, double min_scale,
                  double max_scale, const cv::Scalar& colour, int thickness);

}  // namespace sam::synth::draw
