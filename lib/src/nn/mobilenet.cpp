#include "sam/nn/mobilenet.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sam::nn {

std::vector<StageSetting> MobileNetV2Options::default_stages() {
    return {{1, 16, 1, 1}, {6, 24, 2, 2}, {6, 32, 3, 1}, {6, 64, 2, 1}};
}

nlohmann::json MobileNetV2Options::to_json() const {
    nlohmann::json stages = nlohmann::json::array();
    for (const auto& s : stages_) stages.push_back(nlohmann::json::array({s.expand, s.channels, s.repeats, s.stride}));
    return {{"type", "mobilenet_v2"},
            {"in_channels", in_channels_},
            {"width_mult", width_mult_},
            {"stem_channels", stem_channels_},
            {"stem_stride", stem_stride_},
            {"stages", stages},
            {"valid_padding", valid_padding_}};
}

MobileNetV2Options MobileNetV2Options::from_json(const nlohmann::json& j) {
    try {
        if (j.value("type", std::string()) != "mobilenet_v2")
            throw std::invalid_argument("encoder type is not mobilenet_v2");
        MobileNetV2Options o;
        o.in_channels(j.at("in_channels").get<int>());
        o.width_mult(j.at("width_mult").get<double>());
        o.stem_channels(j.at("stem_channels").get<int>());
        o.stem_stride(j.at("stem_stride").get<int>());
        o.valid_padding(j.at("valid_padding").get<bool>());
        std::vector<StageSetting> stages;
        for (const auto& s : j.at("stages")) {
            if (!s.is_array() || s.size() != 4) throw std::invalid_argument("stage is not [t, c, n, s]");
            stages.push_back({s[0].get<int>(), s[1].get<int>(), s[2].get<int>(), s[3].get<int>()});
        }
        o.stages(stages);
        if (o.in_channels() < 1 || o.width_mult() <= 0 || o.stem_stride() < 1 || stages.empty())
            throw std::invalid_argument("encoder field out of range");
        for (const auto& s : stages)
            if (s.expand < 1 || s.channels < 1 || s.repeats < 1 || s.stride < 1 || s.stride > 2)
                throw std::invalid_argument("encoder stage out of range");
        return o;
    } catch (const nlohmann::json::exception& e) {
        throw std::invalid_argument(std::string("encoder: ") + e.what());
    }
}

int scaled_channels(int channels, double width_mult) {
    const double v = channels * width_mult;
    int r = std::max(8, static_cast<int>(v + 4) / 8 * 8);
    if (r < 0.9 * v) r += 8;  // as torchvision's _make_divisible: never drop more than 10%
    return r;
}

ConvBnReluImpl::ConvBnReluImpl(int in, int out, int kernel, int stride, int groups, bool pad, bool relu)
    : m_relu(relu) {
    m_conv = register_module("conv", torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, kernel)
                                                           .stride(stride)
                                                           .padding(pad ? kernel / 2 : 0)
                                                           .groups(groups)
                                                           .bias(false)));
    m_bn = register_module("bn", torch::nn::BatchNorm2d(out));
}

torch::Tensor ConvBnReluImpl::forward(const torch::Tensor& x) {
    auto y = m_bn(m_conv(x));
    return m_relu ? torch::clamp(y, 0.0, 6.0) : y;  // ReLU6
}

InvertedResidualImpl::InvertedResidualImpl(int in, int out, int stride, int expand, bool valid_padding)
    : m_residual(stride == 1 && in == out) {
    const int hidden = in * expand;
    if (expand != 1) m_body->push_back(ConvBnRelu(in, hidden, 1, 1, 1, false, true));
    m_body->push_back(ConvBnRelu(hidden, hidden, 3, stride, hidden, !valid_padding, true));
    m_body->push_back(ConvBnRelu(hidden, out, 1, 1, 1, false, false));
    register_module("body", m_body);
}

torch::Tensor InvertedResidualImpl::forward(const torch::Tensor& x) {
    auto y = m_body->forward(x);
    if (!m_residual) return y;
    // Valid padding shrinks the map: add the centre of the input (the cells y was computed from).
    const int64_t dh = (x.size(2) - y.size(2)) / 2;
    const int64_t dw = (x.size(3) - y.size(3)) / 2;
    if (dh == 0 && dw == 0) return y + x;
    return y + x.slice(2, dh, dh + y.size(2)).slice(3, dw, dw + y.size(3));
}

MobileNetV2Impl::MobileNetV2Impl(const MobileNetV2Options& options) : m_options(options) {
    const bool pad = !options.valid_padding();
    int channels = scaled_channels(options.stem_channels(), options.width_mult());
    m_layers->push_back(ConvBnRelu(options.in_channels(), channels, 3, options.stem_stride(), 1, pad, true));
    m_total_stride = options.stem_stride();
    for (const auto& s : options.stages()) {
        const int out = scaled_channels(s.channels, options.width_mult());
        for (int i = 0; i < s.repeats; ++i) {
            const int stride = i == 0 ? s.stride : 1;
            m_layers->push_back(InvertedResidual(channels, out, stride, s.expand, options.valid_padding()));
            m_total_stride *= stride;
            channels = out;
        }
    }
    m_out_channels = channels;
    register_module("layers", m_layers);
}

torch::Tensor MobileNetV2Impl::forward(const torch::Tensor& x) { return m_layers->forward(x); }

int MobileNetV2Impl::output_size(int input) const {
    auto conv = [&](int n, int k, int stride) {
        if (!m_options.valid_padding()) return (n + 2 * (k / 2) - k) / stride + 1;
        return n < k ? 0 : (n - k) / stride + 1;
    };
    int n = conv(input, 3, m_options.stem_stride());
    for (const auto& s : m_options.stages())
        for (int i = 0; i < s.repeats; ++i) n = n <= 0 ? 0 : conv(n, 3, i == 0 ? s.stride : 1);
    return n;
}

}  // namespace sam::nn
