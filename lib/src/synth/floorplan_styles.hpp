// Internal: the drawing styles of floor-plans beyond the classic CAD mix (render.hpp's
// FloorplanStyle): robot occupancy grids, textured floors, tiled rooms.
#pragma once

#include <opencv2/core.hpp>

#include "sam/synth/random.hpp"
#include "sam/synth/transform.hpp"
#include "sam/synth/world.hpp"

namespace sam::synth::styles {

// Replaces image (8UC3) with a robot occupancy grid of free_mask (8UC1, 255 = free): free cells
// white, the cells where a scan meets a wall black (a 1-4 px band, ragged, thicker in places,
// with gaps where the scan missed), unknown grey elsewhere; furniture (black blobs, or black
// rims round unknown) where clutter_mask is set (the rooms), small clutter and sensor specks in
// the rest. s: pixels per metre.
void occupancy_grid(cv::Mat& image, const cv::Mat& free_mask, const cv::Mat& clutter_mask, double s, Rng& rng);

// Straight parallel lines (and, with cross, the perpendicular set: tiles) spacing_px apart at
// angle_rad, drawn in colour where mask (8UC1) is set.
void grid_lines(cv::Mat& image, const cv::Mat& mask, double angle_rad, double spacing_px, bool cross,
                const cv::Scalar& colour);

// 255 inside room (its polygon, in the rendering's pixels).
cv::Mat room_mask(const Room& room, const Transform& T, cv::Size size);

}  // namespace sam::synth::styles
