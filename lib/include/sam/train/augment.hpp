// Patch extraction with augmentation: rotation, content scale, flips, colour jitter.
#pragma once

#include <random>

#include <opencv2/core.hpp>

#include "sam/nodes/node_model.hpp"

namespace sam::train {

struct AugmentOptions {
    bool rotate = true;       // uniform angle in [0, 360)
    double min_scale = 0.8;   // content scale, uniform in [min_scale, max_scale]
    double max_scale = 1.0;
    bool flip = true;         // mirror with probability 1/2 (rotation covers the other axis)
    double jitter = 0.15;     // brightness/contrast/per-channel gain amplitude
};

// The patch x patch 8-bit BGR patch of the scaled map centred on native point p, zero outside
// the map. With augment false: an axis-aligned crop, the patch the per-patch scorer takes.
cv::Mat extract_patch(const nodes::ScaledMap& map, cv::Point2d p, int patch, const AugmentOptions& options,
                      std::mt19937_64& rng, bool augment);

}  // namespace sam::train
