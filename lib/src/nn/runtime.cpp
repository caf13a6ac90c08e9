#include "sam/nn/runtime.hpp"

#include <cstring>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace sam::nn {

void set_threads(int threads) {
    at::set_num_threads(threads < 1 ? 2 : threads);
}

void seed(std::uint64_t s) { torch::manual_seed(s); }

namespace {
cv::Mat to_rgb_float(const cv::Mat& img) {
    cv::Mat rgb;
    if (img.channels() == 1) cv::cvtColor(img, rgb, cv::COLOR_GRAY2RGB);
    else if (img.channels() == 3) cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
    else if (img.channels() == 4) cv::cvtColor(img, rgb, cv::COLOR_BGRA2RGB);
    else throw std::invalid_argument("image must have 1, 3 or 4 channels");
    cv::Mat f;
    rgb.convertTo(f, CV_32FC3, 1.0 / 255.0);
    return f;
}
}  // namespace

torch::Tensor image_to_tensor(const cv::Mat& bgr) {
    cv::Mat f = to_rgb_float(bgr);
    auto t = torch::from_blob(f.data, {f.rows, f.cols, 3}, torch::kFloat32);
    return t.permute({2, 0, 1}).unsqueeze(0).contiguous();
}

torch::Tensor patches_to_tensor(const std::vector<cv::Mat>& patches) {
    if (patches.empty()) return torch::empty({0, 3, 0, 0});
    const int h = patches[0].rows, w = patches[0].cols;
    auto out = torch::empty({static_cast<int64_t>(patches.size()), h, w, 3}, torch::kFloat32);
    for (std::size_t i = 0; i < patches.size(); ++i) {
        if (patches[i].rows != h || patches[i].cols != w)
            throw std::invalid_argument("patches_to_tensor: patches differ in size");
        cv::Mat f = to_rgb_float(patches[i]);
        std::memcpy(out[static_cast<int64_t>(i)].data_ptr<float>(), f.ptr<float>(), sizeof(float) * h * w * 3);
    }
    return out.permute({0, 3, 1, 2}).contiguous();
}

}  // namespace sam::nn
