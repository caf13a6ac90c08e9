// Training points for phi_node (SYSTEM.md section 3): positives uniformly within
// positive_radius of each annotated changepoint, negatives elsewhere, negative_ratio times as
// many, mixing hard negatives near junctions (an annulus around changepoints), negatives on the
// annotated routes (corridor and road middles away from changepoints: without them a network
// learns "corridor" rather than "changepoint"), negatives on drawn structure (ink / road pixels
// away from changepoints) and uniform ones.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "sam/train/dataset.hpp"

namespace sam::train {

struct SamplerOptions {
    double positive_radius = 15;        // native px (reference: 15 sketch, 2.5 satellite)
    int positives_per_changepoint = 60;
    double negative_ratio = 1.2;
    double negative_margin = 0;         // min distance of a negative from a changepoint; 0 = max(1.5 r, r + 5)
    double hard_fraction = 0.3;         // annulus [margin, margin + hard_width] around changepoints
    double hard_width = 40;
    // On the annotated edges' segments, jittered by route_jitter. 0.15 is the sketch model's
    // setting (validation F1 .724 against .707 at 0 and .718 at 0.3); the floor-plan and
    // satellite models scored better without (eval/train_default_models.sh).
    double route_fraction = 0.15;
    double route_jitter = 3;            // native px
    double structure_fraction = 0.2;    // on pixels unlike the map's background
    double margin() const { return negative_margin > 0 ? negative_margin : std::max(1.5 * positive_radius, positive_radius + 5); }
};

struct Sample {
    int map = 0;
    cv::Point2d point;  // native pixels
    int label = 0;      // 1 = changepoint
};

// Deterministic for a seed. Positives first (map by map), then negatives.
std::vector<Sample> sample_points(const std::vector<TrainingMap>& maps, const SamplerOptions& options, std::uint64_t seed);

}  // namespace sam::train
