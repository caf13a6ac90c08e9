// Small line-drawing maps for tests: corridors drawn as thick dark lines on white, ground-truth
// changepoints at their junctions, known from the geometry.
#pragma once

#include <random>

#include <opencv2/imgproc.hpp>

#include "sam/train/dataset.hpp"

namespace sam::test {

inline train::TrainingMap corridor_map(unsigned seed, int width = 240, int height = 160) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> jitter(-6, 6);
    train::TrainingMap m;
    m.name = "synthetic" + std::to_string(seed);
    m.image = cv::Mat(height, width, CV_8UC3, cv::Scalar::all(250));
    const int y = height / 2 + jitter(rng);
    const cv::Scalar ink = cv::Scalar::all(30);
    cv::line(m.image, {15, y}, {width - 15, y}, ink, 3);
    // Vertical corridors: up (T), down (T) or both (crossing), at spaced positions.
    for (int x = 50 + jitter(rng); x < width - 40; x += 60 + jitter(rng)) {
        const int kind = static_cast<int>(rng() % 3);
        if (kind != 1) cv::line(m.image, {x, y}, {x, 15}, ink, 3);
        if (kind != 0) cv::line(m.image, {x, y}, {x, height - 15}, ink, 3);
        m.changepoints.emplace_back(x, y);
    }
    return m;
}

}  // namespace sam::test
