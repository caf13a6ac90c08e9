#include "sam/roads/road_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "sam/error.hpp"
#include "sam/nn/model_file.hpp"
#include "sam/nn/runtime.hpp"

namespace sam::roads {

nlohmann::json RoadNetOptions::to_json() const {
    return {{"type", "road_unet"}, {"channels", channels}};
}

RoadNetOptions RoadNetOptions::from_json(const nlohmann::json& j) {
    try {
        if (j.value("type", std::string()) != "road_unet") throw std::invalid_argument("architecture type is not road_unet");
        RoadNetOptions o;
        o.channels = j.at("channels").get<std::vector<int>>();
        if (o.channels.size() < 2 || o.channels.size() > 6) throw std::invalid_argument("road_unet needs 2 to 6 levels");
        for (int c : o.channels)
            if (c < 1 || c > 1024) throw std::invalid_argument("road_unet channel count out of range");
        return o;
    } catch (const nlohmann::json::exception& e) {
        throw std::invalid_argument(std::string("architecture: ") + e.what());
    }
}

namespace {
torch::nn::Sequential double_conv(int in, int out) {
    torch::nn::Sequential s;
    s->push_back(nn::ConvBnRelu(in, out, 3, 1, 1, true, true));
    s->push_back(nn::ConvBnRelu(out, out, 3, 1, 1, true, true));
    return s;
}
}  // namespace

RoadNetImpl::RoadNetImpl(const RoadNetOptions& options) : m_options(options) {
    const auto& c = options.channels;
    const std::size_t levels = c.size();
    for (std::size_t i = 0; i < levels; ++i)
        m_enc.push_back(register_module("enc" + std::to_string(i), double_conv(i == 0 ? 3 : c[i - 1], c[i])));
    // Decoder level i takes the level below (upsampled) and encoder level i.
    for (std::size_t i = 0; i + 1 < levels; ++i) {
        const int below = i + 2 == levels ? c[levels - 1] : c[i + 1];
        m_dec.push_back(register_module("dec" + std::to_string(i), double_conv(below + c[i], c[i])));
    }
    m_head = register_module("head", torch::nn::Conv2d(torch::nn::Conv2dOptions(c[0], 1, 1)));
}

torch::Tensor RoadNetImpl::forward(const torch::Tensor& x) {
    const std::size_t levels = m_enc.size();
    if (x.dim() != 4 || x.size(1) != 3 || x.size(2) % m_options.multiple() != 0 || x.size(3) % m_options.multiple() != 0)
        throw std::invalid_argument("RoadNet: input must be (N, 3, H, W) with H, W multiples of " +
                                    std::to_string(m_options.multiple()));
    std::vector<torch::Tensor> skips;
    torch::Tensor y = x;
    for (std::size_t i = 0; i < levels; ++i) {
        if (i > 0) y = torch::max_pool2d(y, 2);
        y = m_enc[i]->forward(y);
        skips.push_back(y);
    }
    for (std::size_t k = levels - 1; k-- > 0;) {
        const auto& skip = skips[k];
        y = torch::upsample_nearest2d(y, {skip.size(2), skip.size(3)});
        y = m_dec[k]->forward(torch::cat({y, skip}, 1));
    }
    return m_head(y);
}

nlohmann::json RoadModelParams::to_json() const {
    return {{"input_scale", input_scale}, {"threshold", threshold}, {"road_width_px", road_width_px},
            {"positive_px", positive_px}, {"ignore_px", ignore_px}};
}

RoadModelParams RoadModelParams::from_json(const nlohmann::json& j) {
    RoadModelParams p;
    p.input_scale = j.value("input_scale", p.input_scale);
    p.threshold = j.value("threshold", p.threshold);
    p.road_width_px = j.value("road_width_px", p.road_width_px);
    p.positive_px = j.value("positive_px", p.positive_px);
    p.ignore_px = j.value("ignore_px", p.ignore_px);
    if (!(p.input_scale > 0) || p.input_scale > 8 || !(p.threshold >= 0 && p.threshold <= 1) || !(p.road_width_px >= 0) ||
        !std::isfinite(p.road_width_px) || !(p.positive_px > 0) || !(p.ignore_px >= p.positive_px) || !std::isfinite(p.ignore_px))
        throw std::invalid_argument("road model parameters out of range");
    return p;
}

void RoadModel::save(const std::string& path, bool overwrite) {
    nlohmann::json c = card;
    c["model_type"] = "road";
    c["architecture"] = net->options().to_json();
    c["params"] = params.to_json();
    nn::write_model_file(path, c, *net, overwrite);
}

RoadModel RoadModel::load(const std::string& path) {
    nn::ModelFile f = nn::read_model_file(path, "road");
    RoadModel m;
    try {
        m.net = RoadNet(RoadNetOptions::from_json(f.card.at("architecture")));
        m.params = RoadModelParams::from_json(f.card.value("params", nlohmann::json::object()));
    } catch (const std::exception& e) {
        throw FormatError(path, 0, std::string("bad road model card: ") + e.what());
    }
    nn::load_weights(*m.net, f);
    m.net->eval();
    m.card = std::move(f.card);
    return m;
}

torch::Tensor road_input(const cv::Mat& bgr, int multiple) {
    const int ph = (multiple - bgr.rows % multiple) % multiple, pw = (multiple - bgr.cols % multiple) % multiple;
    cv::Mat padded;
    cv::copyMakeBorder(bgr, padded, 0, ph, 0, pw, bgr.rows > ph && bgr.cols > pw ? cv::BORDER_REFLECT_101 : cv::BORDER_REPLICATE);
    return nn::image_to_tensor(padded) - 0.5;
}

cv::Mat road_probability(const cv::Mat& image, RoadModel& model) {
    if (image.empty()) throw std::invalid_argument("road_probability: empty image");
    cv::Mat bgr;
    if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
    else if (image.channels() == 4) cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
    else bgr = image;
    const double s = model.params.input_scale;
    cv::Mat scaled = bgr;
    if (s != 1.0) {
        const cv::Size size(std::max(1, static_cast<int>(std::lround(bgr.cols * s))), std::max(1, static_cast<int>(std::lround(bgr.rows * s))));
        cv::resize(bgr, scaled, size, 0, 0, s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    }
    cv::Mat prob(scaled.rows, scaled.cols, CV_32F);
    nn::parallel_tasks(1, [&](std::size_t) {
        torch::NoGradGuard no_grad;
        model.net->eval();
        auto logits = model.net->forward(road_input(scaled, model.net->options().multiple()));
        auto p = torch::sigmoid(logits)[0][0].slice(0, 0, scaled.rows).slice(1, 0, scaled.cols).contiguous();
        std::memcpy(prob.ptr<float>(), p.data_ptr<float>(), sizeof(float) * static_cast<std::size_t>(scaled.rows) * scaled.cols);
    });
    if (s == 1.0) return prob;
    cv::Mat out;
    cv::resize(prob, out, bgr.size(), 0, 0, cv::INTER_LINEAR);
    return out;
}

RoadReadResult read_with_roads(const cv::Mat& image, RoadModel& model, const RoadReadOptions& o) {
    RoadReadResult r;
    const cv::Mat prob = road_probability(image, model);
    const double t = o.threshold >= 0 ? o.threshold : model.params.threshold;
    cv::Mat bin = prob > t;  // 0 / 255
    r.mask = bin;
    osm::FromMaskOptions fo = o.from_mask;
    fo.destinations = o.destinations;
    if (fo.road_width_px <= 0 && model.params.road_width_px > 0) fo.road_width_px = model.params.road_width_px / model.params.input_scale;
    r.sam = osm::sam_from_mask(bin, fo, &r.stats);
    return r;
}

cv::Mat road_target(const Sam& sam, cv::Size size, double positive_px, double ignore_px) {
    cv::Mat t(size, CV_32F, cv::Scalar(0));
    constexpr int shift = 4;
    auto pt = [&](NodeId v) {
        const auto& n = sam.node(v);
        return cv::Point(static_cast<int>(std::lround(n.x * (1 << shift))), static_cast<int>(std::lround(n.y * (1 << shift))));
    };
    const int wi = std::max(1, static_cast<int>(std::lround(2 * ignore_px + 1)));
    const int wp = std::max(1, static_cast<int>(std::lround(2 * positive_px + 1)));
    for (int pass = 0; pass < 2; ++pass)
        for (EdgeId e : sam.edges())
            cv::line(t, pt(sam.source(e)), pt(sam.target(e)), cv::Scalar(pass == 0 ? 0.5 : 1.0), pass == 0 ? wi : wp,
                     cv::LINE_8, shift);
    return t;
}

}  // namespace sam::roads
