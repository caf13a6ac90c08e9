// Pictures of episodes for reports: the world's free space, the route, the true path, failures.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "sam/sim/episode.hpp"

namespace sam::sim {

struct PictureOptions {
    double pixels_per_metre = 10.0;
    bool node_labels = false;       // write route node indices
};

// An 8-bit BGR picture, north up: free space light, walls dark, the route's edges (blue) and
// nodes (goals larger), the driven path (green, red after the first failure), failures (red X),
// the start (green disc). trace may be null (route only).
cv::Mat draw_episode(const SimWorld& world, const Sam& truth, const Route& route, const Trace* trace,
                     const PictureOptions& options = {});

// draw_episode written as PNG (atomically, through sam_io). Throws IoError when it cannot.
void write_episode_picture(const std::string& path, const SimWorld& world, const Sam& truth, const Route& route,
                           const Trace* trace, const PictureOptions& options = {});

}  // namespace sam::sim
