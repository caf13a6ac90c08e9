// MobileNetV2 encoder (Sandler et al. 2018) with a configurable width multiplier, input
// channels and stage list, shared by phi_node and phi_edge.
//
// With valid_padding (the default) every convolution is unpadded and residuals are centre-
// cropped, so the value at an output cell depends only on the input window above it. Running
// the encoder over a whole (zero-padded) image then gives exactly the features that separate
// patch forward passes would give at the points of a lattice with the encoder's stride: the
// fully-convolutional evaluation that makes dense node scoring cheap.
#pragma once

#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

namespace sam::nn {

// One MobileNetV2 stage: `repeats` inverted residual blocks with expansion factor `expand`,
// `channels` output channels (before the width multiplier), the first with `stride`.
struct StageSetting {
    int expand = 6;
    int channels = 16;
    int repeats = 1;
    int stride = 1;
    friend bool operator==(const StageSetting&, const StageSetting&) = default;
};

struct MobileNetV2Options {
    MobileNetV2Options() = default;
    explicit MobileNetV2Options(int in_channels) : in_channels_(in_channels) {}
    TORCH_ARG(int, in_channels) = 3;
    TORCH_ARG(double, width_mult) = 0.5;
    TORCH_ARG(int, stem_channels) = 32;   // before the width multiplier
    TORCH_ARG(int, stem_stride) = 2;
    // Default: MobileNetV2's first four stages with stride 4 overall, enough for 61 px patches.
    TORCH_ARG(std::vector<StageSetting>, stages) = default_stages();
    TORCH_ARG(bool, valid_padding) = true;

public:  // TORCH_ARG leaves the section private
    static std::vector<StageSetting> default_stages();
    // Round trip through the model card. from_json throws std::invalid_argument on bad fields.
    nlohmann::json to_json() const;
    static MobileNetV2Options from_json(const nlohmann::json& j);
};

// Channels after the width multiplier, rounded to a multiple of 8 as in MobileNetV2 (>= 8).
int scaled_channels(int channels, double width_mult);

class ConvBnReluImpl : public torch::nn::Module {
public:
    ConvBnReluImpl(int in, int out, int kernel, int stride, int groups, bool pad, bool relu);
    torch::Tensor forward(const torch::Tensor& x);

private:
    torch::nn::Conv2d m_conv{nullptr};
    torch::nn::BatchNorm2d m_bn{nullptr};
    bool m_relu;
};
TORCH_MODULE(ConvBnRelu);

class InvertedResidualImpl : public torch::nn::Module {
public:
    InvertedResidualImpl(int in, int out, int stride, int expand, bool valid_padding);
    torch::Tensor forward(const torch::Tensor& x);

private:
    torch::nn::Sequential m_body;
    bool m_residual;
};
TORCH_MODULE(InvertedResidual);

class MobileNetV2Impl : public torch::nn::Module {
public:
    explicit MobileNetV2Impl(const MobileNetV2Options& options = {});
    // (N, in_channels, H, W) -> (N, out_channels(), H', W').
    torch::Tensor forward(const torch::Tensor& x);
    int out_channels() const { return m_out_channels; }
    // Product of all strides.
    int total_stride() const { return m_total_stride; }
    // Spatial output size for an input of `input` pixels along one axis (valid padding);
    // <= 0 when the input is too small.
    int output_size(int input) const;
    const MobileNetV2Options& options() const { return m_options; }

private:
    MobileNetV2Options m_options;
    torch::nn::Sequential m_layers;
    int m_out_channels = 0;
    int m_total_stride = 1;
};
TORCH_MODULE(MobileNetV2);

}  // namespace sam::nn
