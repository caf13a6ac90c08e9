#include "sam/roads/road_train.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "sam/nn/runtime.hpp"

namespace sam::roads {

namespace {

struct Prepared {
    std::string name;
    cv::Mat image;   // BGR at the model's scale
    cv::Mat target;  // CV_32F 0 / 0.5 / 1
};

Prepared prepare(const io::AnnotatedMap& m, const RoadModelParams& p) {
    Prepared out;
    out.name = m.name;
    Sam sam = m.sam;
    cv::Mat img = m.image;
    if (p.input_scale != 1.0) {
        img = io::resample(m.image, p.input_scale);
        io::scale_positions(sam, p.input_scale, img.size());
    }
    out.image = img;
    out.target = road_target(sam, img.size(), p.positive_px, p.ignore_px, p.centre_lines);
    return out;
}

// Dihedral transform k (0..7) of a matrix: transpose when k & 4, then flips.
cv::Mat dihedral(const cv::Mat& m, int k) {
    cv::Mat r = m;
    if (k & 4) cv::transpose(m, r);
    if (k & 1) cv::flip(r, r, 1);
    if (k & 2) cv::flip(r, r, 0);
    return r.clone();
}

}  // namespace

RoadModel train_road_model(const std::vector<io::AnnotatedMap>& maps, const RoadTrainOptions& o) {
    if (o.crop % o.net.multiple() != 0 || o.crop < o.net.multiple())
        throw std::invalid_argument("road crop size must be a multiple of " + std::to_string(o.net.multiple()));
    std::vector<Prepared> data;
    std::vector<double> area;
    std::size_t edges = 0;
    for (const auto& m : maps) {
        if (m.sam.num_edges() == 0) continue;
        edges += m.sam.num_edges();
        data.push_back(prepare(m, o.params));
        area.push_back(static_cast<double>(data.back().image.total()));
    }
    if (data.empty()) throw std::invalid_argument("no annotated edge in the training maps");
    nn::seed(o.seed);
    RoadModel model;
    model.params = o.params;
    model.net = RoadNet(o.net);
    model.net->train();
    std::mt19937_64 rng(o.seed * 0x9E3779B97F4A7C15ULL + 7);
    std::discrete_distribution<std::size_t> pick(area.begin(), area.end());
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    torch::optim::Adam opt(model.net->parameters(), torch::optim::AdamOptions(o.lr));
    const auto start = std::chrono::steady_clock::now();
    double running = 0;
    const int C = o.crop;
    for (int step = 0; step < o.steps; ++step) {
        const double lr = o.lr * 0.5 * (1 + std::cos(std::numbers::pi * step / std::max(1, o.steps)));
        for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
        auto x = torch::empty({o.batch, C, C, 3}, torch::kFloat32);
        auto y = torch::empty({o.batch, C, C}, torch::kFloat32);
        for (int b = 0; b < o.batch; ++b) {
            const Prepared& d = data[pick(rng)];
            // A crop, padded (reflected image, unscored target) where the map is smaller.
            const int W = d.image.cols, H = d.image.rows;
            const int x0 = W > C ? static_cast<int>(rng() % static_cast<std::uint64_t>(W - C + 1)) : 0;
            const int y0 = H > C ? static_cast<int>(rng() % static_cast<std::uint64_t>(H - C + 1)) : 0;
            const cv::Rect r(x0, y0, std::min(C, W), std::min(C, H));
            cv::Mat img, tgt;
            cv::copyMakeBorder(d.image(r), img, 0, C - r.height, 0, C - r.width, cv::BORDER_REFLECT_101);
            cv::copyMakeBorder(d.target(r), tgt, 0, C - r.height, 0, C - r.width, cv::BORDER_CONSTANT, cv::Scalar(0.5));
            const int k = static_cast<int>(rng() % 8);
            img = dihedral(img, k);
            tgt = dihedral(tgt, k);
            cv::Mat rgb;
            cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
            const double gain = 0.8 + 0.4 * unit(rng), bias = 0.1 * (2 * unit(rng) - 1);
            rgb.convertTo(rgb, CV_32FC3, gain / 255.0, bias - 0.5);
            std::memcpy(x[b].data_ptr<float>(), rgb.ptr<float>(), sizeof(float) * C * C * 3);
            std::memcpy(y[b].data_ptr<float>(), tgt.ptr<float>(), sizeof(float) * C * C);
        }
        x = x.permute({0, 3, 1, 2}).contiguous();
        auto logits = model.net->forward(x).squeeze(1);
        auto scored = (y != 0.5).to(torch::kFloat32);
        auto road = (y == 1.0).to(torch::kFloat32);
        auto w = scored * (1.0 + (o.pos_weight - 1.0) * road);
        auto loss = torch::binary_cross_entropy_with_logits(logits, road, w, {}, torch::Reduction::Sum) /
                    torch::clamp_min(w.sum(), 1.0);
        opt.zero_grad();
        loss.backward();
        opt.step();
        const double l = loss.item<double>();
        running = step == 0 ? l : 0.98 * running + 0.02 * l;
        if (o.progress) {
            RoadTrainProgress p;
            p.step = step + 1;
            p.steps = o.steps;
            p.loss = running;
            p.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            p.eta_s = p.elapsed_s / (step + 1) * (o.steps - step - 1);
            o.progress(p);
        }
    }
    model.net->eval();
    nlohmann::json names = nlohmann::json::array();
    for (const auto& m : maps) names.push_back({{"name", m.name}, {"source", m.source}, {"edges", m.sam.num_edges()}});
    model.card["training"] = {{"maps", names},
                              {"edges", edges},
                              {"seed", o.seed},
                              {"steps", o.steps},
                              {"batch", o.batch},
                              {"crop", o.crop},
                              {"optimizer", "adam, cosine decay"},
                              {"lr", o.lr},
                              {"pos_weight", o.pos_weight},
                              {"augment", "dihedral, gain 0.8-1.2, bias +-0.1"},
                              {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}};
    return model;
}

RoadValidation validate_road_model(RoadModel& model, const std::vector<io::AnnotatedMap>& maps, bool tune) {
    // Histograms of the probability on road and background pixels, 100 bins.
    std::vector<double> on(101, 0), off(101, 0);
    RoadValidation v;
    for (const auto& m : maps) {
        v.maps.push_back(m.name);
        const cv::Mat prob = road_probability(m.image, model);
        const cv::Mat t = road_target(m.sam, m.image.size(), model.params.positive_px, model.params.ignore_px, model.params.centre_lines);
        for (int r = 0; r < prob.rows; ++r)
            for (int c = 0; c < prob.cols; ++c) {
                const float tv = t.at<float>(r, c);
                if (tv == 0.5f) continue;
                const int bin = std::clamp(static_cast<int>(prob.at<float>(r, c) * 100), 0, 100);
                (tv == 1.0f ? on : off)[static_cast<std::size_t>(bin)] += 1;
            }
    }
    auto at = [&](double threshold, RoadValidation& out) {
        double tp = 0, fp = 0, fn = 0;
        for (int b = 0; b <= 100; ++b) {
            const bool above = b >= static_cast<int>(std::ceil(threshold * 100));
            (above ? tp : fn) += on[static_cast<std::size_t>(b)];
            if (above) fp += off[static_cast<std::size_t>(b)];
        }
        out.threshold = threshold;
        out.precision = tp + fp > 0 ? tp / (tp + fp) : 0;
        out.recall = tp + fn > 0 ? tp / (tp + fn) : 0;
        out.f1 = out.precision + out.recall > 0 ? 2 * out.precision * out.recall / (out.precision + out.recall) : 0;
    };
    at(model.params.threshold, v);
    if (tune) {
        RoadValidation best = v, cur = v;
        for (int k = 5; k <= 95; k += 5) {
            at(k / 100.0, cur);
            if (cur.f1 > best.f1) best = cur;
        }
        v = best;
        model.params.threshold = v.threshold;
    }
    return v;
}

}  // namespace sam::roads
