// Internal: rasterising world geometry through a transform (shared by the renderers).
#pragma once

#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "sam/synth/transform.hpp"
#include "sam/synth/world.hpp"

namespace sam::synth::raster {

constexpr int kShift = 3;  // sub-pixel bits for cv::fillPoly / cv::line

// World polygon (or polyline) -> pixel points, densified when the transform warps so that
// straight world edges bend with the warp.
std::vector<Vec2> to_pixels(const std::vector<Vec2>& world, const Transform& T, bool closed, double step_px = 6.0);
std::vector<cv::Point> fixed(const std::vector<Vec2>& px);
inline cv::Point fixed(const Vec2& p) { return {static_cast<int>(std::lround(p.x() * (1 << kShift))), static_cast<int>(std::lround(p.y() * (1 << kShift)))}; }

void fill(cv::Mat& img, const std::vector<Vec2>& px, const cv::Scalar& colour, int line_type = cv::LINE_8);
void fill_many(cv::Mat& img, const std::vector<std::vector<Vec2>>& px, const cv::Scalar& colour, int line_type = cv::LINE_8);
void polyline(cv::Mat& img, const std::vector<Vec2>& px, bool closed, const cv::Scalar& colour, int thickness,
              int line_type = cv::LINE_AA);

std::vector<Vec2> circle(const Vec2& c, double r, int n = 16);

// Free-space pieces of a corridor in world metres: one quad per polyline segment (extended
// into its junctions so corners are square), discs at bends and junctions.
std::vector<std::vector<Vec2>> corridor_pieces(const World& w, int corridor, double width_scale = 1.0);
// The opening of a door: from the corridor centre-line through the wall into the room.
std::vector<Vec2> door_opening(const World& w, const Door& d);
// Points that bound the world's geometry (for fitting a transform).
std::vector<Vec2> extent_points(const World& w);

struct FreeOptions {
    bool rooms = true;         // rooms with a door are free space
    bool doorless_rooms = true;
};
// 255 where the world is free space, in the rendering's pixels.
cv::Mat free_mask(const World& w, const Transform& T, cv::Size size, const FreeOptions& options = {});

}  // namespace sam::synth::raster
