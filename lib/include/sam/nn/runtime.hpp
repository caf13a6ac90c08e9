// LibTorch runtime settings and image <-> tensor conversion shared by the network stages.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>

#include <opencv2/core.hpp>
#include <torch/torch.h>

namespace sam::nn {

// Sets how many threads the network stages use (threads < 1 means 2) and pins LibTorch's own
// intra-op threads and OpenBLAS's threads to one. Those libraries split reductions by their
// thread count and pick other kernels on one thread than on several (LibTorch runs a 1x1
// convolution through OpenBLAS on one thread and through oneDNN on more), so scores would
// change in their last digits with --threads and OMP_NUM_THREADS. Instead every forward pass
// runs on one thread, and the stages run independent passes side by side (parallel_tasks):
// the same bytes whatever the thread count.
void set_threads(int threads);

// The count set_threads was given (2 before any call).
int threads();

// The threads one LibTorch operation uses, and OpenBLAS's (0 when the BLAS is not OpenBLAS):
// what the arithmetic depends on, recorded in sam-read's provenance. Both 1 after set_threads.
int torch_threads();
int blas_threads();

// Runs task(0) ... task(n - 1), on up to threads() threads. Each task runs whole on one thread
// with gradients off (LibTorch's grad mode is per thread), so a task computes the same bytes
// whichever thread runs it and whatever runs beside it; tasks must only write their own
// results. Rethrows the exception of the lowest-numbered task that threw, after all finished.
// Calls set_threads(threads()) first when LibTorch is not on one thread per operation. Called
// from inside a task that runs beside others, it runs its tasks in turn on the calling thread.
void parallel_tasks(std::size_t n, const std::function<void(std::size_t)>& task);

// Seeds LibTorch's generator (deterministic results for a seed).
void seed(std::uint64_t seed);

// 8-bit BGR (or grey) image -> (1, 3, H, W) float RGB in [0, 1], contiguous.
torch::Tensor image_to_tensor(const cv::Mat& bgr);

// Batch of 8-bit BGR patches of one size -> (N, 3, H, W) float RGB in [0, 1].
torch::Tensor patches_to_tensor(const std::vector<cv::Mat>& patches);

}  // namespace sam::nn
