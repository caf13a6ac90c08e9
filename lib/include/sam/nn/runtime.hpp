// LibTorch runtime settings and image <-> tensor conversion shared by the network stages.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>
#include <torch/torch.h>

namespace sam::nn {

// Sets LibTorch's intra-op threads (LibTorch defaults to 1 here); threads < 1 means 2.
void set_threads(int threads);

// Seeds LibTorch's generator (deterministic results on one thread).
void seed(std::uint64_t seed);

// 8-bit BGR (or grey) image -> (1, 3, H, W) float RGB in [0, 1], contiguous.
torch::Tensor image_to_tensor(const cv::Mat& bgr);

// Batch of 8-bit BGR patches of one size -> (N, 3, H, W) float RGB in [0, 1].
torch::Tensor patches_to_tensor(const std::vector<cv::Mat>& patches);

}  // namespace sam::nn
