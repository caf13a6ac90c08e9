#include "sam/roads/road_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "sam/error.hpp"
#include "sam/graph/union_find.hpp"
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
    nlohmann::json j = {{"input_scale", input_scale}, {"threshold", threshold}, {"road_width_px", road_width_px},
                        {"positive_px", positive_px}, {"ignore_px", ignore_px}};
    // Written only when set, so the satellite model's card keeps its form.
    if (centre_lines) j["centre_lines"] = true;
    if (free_space_width) {
        j["free_space_width"] = true;
        j["free_threshold"] = free_threshold;
    }
    if (node_k > 0) j["node_k"] = node_k;
    if (keep_pieces != 1) j["keep_pieces"] = keep_pieces;
    if (!fallback.empty()) j["fallback"] = fallback;
    if (bridge_k > 0) {
        j["bridge_k"] = bridge_k;
        j["bridge_threshold"] = bridge_threshold;
        j["bridge_free_space"] = bridge_free_space;
    }
    return j;
}

RoadModelParams RoadModelParams::from_json(const nlohmann::json& j) {
    RoadModelParams p;
    p.input_scale = j.value("input_scale", p.input_scale);
    p.threshold = j.value("threshold", p.threshold);
    p.road_width_px = j.value("road_width_px", p.road_width_px);
    p.positive_px = j.value("positive_px", p.positive_px);
    p.ignore_px = j.value("ignore_px", p.ignore_px);
    p.centre_lines = j.value("centre_lines", p.centre_lines);
    p.free_space_width = j.value("free_space_width", p.free_space_width);
    p.free_threshold = j.value("free_threshold", p.free_threshold);
    p.node_k = j.value("node_k", p.node_k);
    p.bridge_k = j.value("bridge_k", p.bridge_k);
    p.bridge_threshold = j.value("bridge_threshold", p.bridge_threshold);
    p.bridge_free_space = j.value("bridge_free_space", p.bridge_free_space);
    p.keep_pieces = j.value("keep_pieces", p.keep_pieces);
    p.fallback = j.value("fallback", p.fallback);
    // A file name beside the model, no path: the chain stays inside the model folder.
    if (!p.fallback.empty() && (p.fallback.find_first_of("/\\") != std::string::npos || p.fallback == "." ||
                                p.fallback == ".." || p.fallback.size() < 4 || p.fallback.substr(p.fallback.size() - 3) != ".pt"))
        throw std::invalid_argument("road model fallback must be the file name of a .pt road model beside it, not \"" +
                                    p.fallback + "\"");
    if (p.keep_pieces < 0) throw std::invalid_argument("road model keep_pieces must be 0 (any) or a number of pieces");
    if (!(p.bridge_k >= 0) || p.bridge_k > 100 || !std::isfinite(p.bridge_threshold) || p.bridge_threshold >= 1)
        throw std::invalid_argument("road model gap-bridging parameters out of range");
    if (p.free_threshold < 0 || p.free_threshold > 254 || !(p.node_k >= 0) || p.node_k > 10)
        throw std::invalid_argument("road model parameters out of range");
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

cv::Mat road_probability(const cv::Mat& image, RoadModel& model, const RoadTiling& tiling) {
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
    const int multiple = model.net->options().multiple();
    // The probability of `part` of the map, scored with `context` around it (context holds part).
    auto score = [&](const cv::Rect& context, const cv::Rect& part) {
        const cv::Mat in = scaled(context);
        auto logits = model.net->forward(road_input(in, multiple));
        auto p = torch::sigmoid(logits)[0][0].slice(0, 0, in.rows).slice(1, 0, in.cols).contiguous();
        const cv::Mat whole(in.rows, in.cols, CV_32F, p.data_ptr<float>());
        whole(part - context.tl()).copyTo(prob(part));
    };
    nn::parallel_tasks(1, [&](std::size_t) {
        torch::NoGradGuard no_grad;
        model.net->eval();
        const cv::Rect all(0, 0, scaled.cols, scaled.rows);
        if (static_cast<double>(scaled.total()) <= tiling.whole_max_pixels) {
            score(all, all);
            return;
        }
        // Tile corners and margins on the pooling grid (multiples of the model's multiple).
        const int tile = std::max(multiple, tiling.tile_px / multiple * multiple);
        const int margin = (std::max(0, tiling.margin_px) + multiple - 1) / multiple * multiple;
        for (int y = 0; y < scaled.rows; y += tile)
            for (int x = 0; x < scaled.cols; x += tile) {
                const cv::Rect part = cv::Rect(x, y, tile, tile) & all;
                const cv::Rect context = cv::Rect(x - margin, y - margin, tile + 2 * margin, tile + 2 * margin) & all;
                score(context, part);
            }
    });
    if (s == 1.0) return prob;
    cv::Mat out;
    cv::resize(prob, out, bgr.size(), 0, 0, cv::INTER_LINEAR);
    return out;
}

int free_space_threshold(const cv::Mat& grey, int base, int* plateau) {
    if (plateau) *plateau = -1;
    if (grey.empty() || grey.type() != CV_8UC1) return base;
    std::array<double, 256> hist{};
    for (int y = 0; y < grey.rows; ++y) {
        const auto* row = grey.ptr<unsigned char>(y);
        for (int x = 0; x < grey.cols; ++x) hist[row[x]] += 1;
    }
    const double min_mass = 0.10 * static_cast<double>(grey.total());  // 3%: thin light ink too (eval/README.md)
    // Free space brighter than the plateau must remain: the paper of a plan (236-255 in the
    // generated ones) is no plateau to rise above.
    std::array<double, 257> above{};  // above[v]: pixels at v or brighter
    for (int v = 255; v >= 0; --v) above[static_cast<std::size_t>(v)] = above[static_cast<std::size_t>(v) + 1] + hist[static_cast<std::size_t>(v)];
    const double min_free = 0.05 * static_cast<double>(grey.total());
    int best = -1;
    for (int v = std::max(base + 1, 2); v <= 240; ++v) {
        if (above[static_cast<std::size_t>(v) + 6] < min_free) break;
        double mass = 0;
        bool peak = true;
        for (int d = -2; d <= 2; ++d) {
            mass += hist[static_cast<std::size_t>(v + d)];
            if (d != 0 && hist[static_cast<std::size_t>(v + d)] > hist[static_cast<std::size_t>(v)]) peak = false;
        }
        if (peak && mass >= min_mass) best = v;
    }
    if (best < 0) return base;
    if (plateau) *plateau = best;
    return std::max(base, best + 2);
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
    if (model.params.node_k > 0) fo.node_k = model.params.node_k;
    if (model.params.free_space_width && fo.free_space.empty()) {
        cv::Mat grey;
        if (image.channels() == 1) grey = image;
        else cv::cvtColor(image, grey, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
        r.free_threshold = free_space_threshold(grey, model.params.free_threshold, &r.grey_plateau);
        fo.free_space = grey > r.free_threshold;
    }
    if (model.params.bridge_k > 0 && fo.bridge_gap_k <= 0) {
        fo.bridge_gap_k = model.params.bridge_k;
        cv::Mat through = cv::Mat::zeros(prob.size(), CV_8UC1);
        if (model.params.bridge_threshold >= 0) through = prob > model.params.bridge_threshold;
        if (model.params.bridge_free_space && !fo.free_space.empty()) through |= fo.free_space;
        fo.bridge_through = through;
    }
    r.sam = osm::sam_from_mask(bin, fo, &r.stats);
    return r;
}

std::vector<std::pair<cv::Point2d, cv::Point2d>> centre_line_segments(const Sam& sam) {
    std::map<NodeId, std::size_t> index;
    std::vector<NodeId> nodes;
    for (NodeId v : sam.nodes()) {
        index[v] = nodes.size();
        nodes.push_back(v);
    }
    const std::size_t n = nodes.size();
    DisjointSets<std::size_t> sets(n);
    for (EdgeId e : sam.edges()) {
        const int bi = sam.edge(e).behaviour;
        const std::string& b = sam.behaviours().contains(bi) ? sam.behaviours().name(bi) : std::string();
        if (b.find("left") != std::string::npos || b.find("right") != std::string::npos) {
            sets.unite(index[sam.source(e)], index[sam.target(e)]);
        }
    }
    auto pos = [&](std::size_t i) { return cv::Point2d(sam.node(nodes[i]).x, sam.node(nodes[i]).y); };
    // Least squares over the arms' outgoing edge lines: sum (I - d d^T) (c - p) = 0.
    std::vector<cv::Matx22d> A(n, cv::Matx22d::zeros());
    std::vector<cv::Vec2d> rhs(n, cv::Vec2d(0, 0)), mean(n, cv::Vec2d(0, 0));
    std::vector<int> members(n, 0), lines(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t r = sets.find(i);
        mean[r] += cv::Vec2d(pos(i).x, pos(i).y);
        ++members[r];
    }
    for (EdgeId e : sam.edges()) {
        const std::size_t s = index[sam.source(e)], t = index[sam.target(e)];
        for (auto [a, b] : {std::pair{s, t}, std::pair{t, s}}) {
            const std::size_t r = sets.find(a);
            if (r == sets.find(b) || members[r] < 2) continue;
            cv::Point2d d = pos(b) - pos(a);
            const double len = std::hypot(d.x, d.y);
            if (len <= 0) continue;
            d *= 1.0 / len;
            const cv::Matx22d P(1 - d.x * d.x, -d.x * d.y, -d.x * d.y, 1 - d.y * d.y);
            A[r] += P;
            rhs[r] += P * cv::Vec2d(pos(a).x, pos(a).y);
            ++lines[r];
        }
    }
    std::vector<cv::Point2d> centre(n);
    for (std::size_t r = 0; r < n; ++r) {
        if (sets.find(r) != r) continue;
        const cv::Vec2d m = mean[r] * (1.0 / members[r]);
        centre[r] = {m[0], m[1]};
        if (members[r] < 2 || lines[r] < 2) continue;
        double spread = 0;
        for (std::size_t i = 0; i < n; ++i)
            if (sets.find(i) == r) spread = std::max(spread, std::hypot(pos(i).x - m[0], pos(i).y - m[1]));
        const cv::Matx22d& M = A[r];
        const double det = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
        if (std::abs(det) < 1e-6 * lines[r] * lines[r]) continue;  // parallel arms (a straight pass)
        const cv::Vec2d c = M.inv() * rhs[r];
        if (std::hypot(c[0] - m[0], c[1] - m[1]) <= 2.0 * spread) centre[r] = {c[0], c[1]};
    }
    std::vector<std::pair<cv::Point2d, cv::Point2d>> out;
    std::set<std::pair<std::size_t, std::size_t>> seen;
    for (EdgeId e : sam.edges()) {
        std::size_t a = sets.find(index[sam.source(e)]), b = sets.find(index[sam.target(e)]);
        if (a == b) continue;
        if (a > b) std::swap(a, b);
        if (seen.insert({a, b}).second) out.emplace_back(centre[a], centre[b]);
    }
    return out;
}

cv::Mat road_target(const Sam& sam, cv::Size size, double positive_px, double ignore_px, bool centre_lines) {
    cv::Mat t(size, CV_32F, cv::Scalar(0));
    constexpr int shift = 4;
    auto pt = [&](cv::Point2d p) {
        return cv::Point(static_cast<int>(std::lround(p.x * (1 << shift))), static_cast<int>(std::lround(p.y * (1 << shift))));
    };
    std::vector<std::pair<cv::Point2d, cv::Point2d>> segments;
    if (centre_lines) {
        segments = centre_line_segments(sam);
    } else {
        for (EdgeId e : sam.edges()) {
            const auto& s = sam.node(sam.source(e));
            const auto& d = sam.node(sam.target(e));
            segments.emplace_back(cv::Point2d(s.x, s.y), cv::Point2d(d.x, d.y));
        }
    }
    const int wi = std::max(1, static_cast<int>(std::lround(2 * ignore_px + 1)));
    const int wp = std::max(1, static_cast<int>(std::lround(2 * positive_px + 1)));
    for (int pass = 0; pass < 2; ++pass)
        for (const auto& [a, b] : segments)
            cv::line(t, pt(a), pt(b), cv::Scalar(pass == 0 ? 0.5 : 1.0), pass == 0 ? wi : wp, cv::LINE_8, shift);
    return t;
}

}  // namespace sam::roads
