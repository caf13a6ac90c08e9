#include "sam/edges/neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace sam::edges {

const char* to_string(Encoding e) { return e == Encoding::stacked ? "stacked" : "per_neighbour"; }

Encoding parse_encoding(const std::string& text) {
    if (text == "stacked") return Encoding::stacked;
    if (text == "per_neighbour" || text == "per-neighbour") return Encoding::per_neighbour;
    throw std::invalid_argument("unknown neighbour encoding '" + text + "' (stacked, per_neighbour)");
}

namespace {

// Affine map from map pixels to input pixels: centre -> middle of the input, then rotate,
// scale and mirror about it.
cv::Matx23d map_to_input(const NodePoint& c, const CropOptions& o, const CropTransform& t) {
    const double s = 1.0 / (o.map_per_input() * t.scale);
    // Image y points down, so a counter-clockwise rotation on screen is clockwise in (x, y).
    const double ca = std::cos(t.rotation_rad), sa = std::sin(t.rotation_rad);
    double a = s * ca, b = s * sa, d = -s * sa, e = s * ca;
    if (t.mirror) {
        a = -a;
        b = -b;
    }
    const double half = o.input_size / 2.0;
    const double cx = c.x + t.shift_x, cy = c.y + t.shift_y;
    return {a, b, half - a * cx - b * cy, d, e, half - d * cx - e * cy};
}

}  // namespace

std::vector<Neighbour> select_neighbours(const std::vector<NodePoint>& nodes, int center, const CropOptions& o,
                                         const CropTransform& t) {
    if (center < 0 || static_cast<std::size_t>(center) >= nodes.size())
        throw std::out_of_range("select_neighbours: centre index out of range");
    const auto& c = nodes[static_cast<std::size_t>(center)];
    std::vector<int> order;
    std::vector<double> dist(nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        dist[i] = std::hypot(nodes[i].x - c.x, nodes[i].y - c.y);
        if (static_cast<int>(i) != center && dist[i] >= o.min_distance) order.push_back(static_cast<int>(i));
    }
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return dist[static_cast<std::size_t>(a)] < dist[static_cast<std::size_t>(b)]; });
    if (order.size() > static_cast<std::size_t>(o.k)) order.resize(static_cast<std::size_t>(o.k));
    const auto m = map_to_input(c, o, t);
    std::vector<Neighbour> out;
    for (int i : order) {
        const auto& n = nodes[static_cast<std::size_t>(i)];
        const double u = m(0, 0) * n.x + m(0, 1) * n.y + m(0, 2);
        const double v = m(1, 0) * n.x + m(1, 1) * n.y + m(1, 2);
        if (u < 0 || v < 0 || u >= o.input_size || v >= o.input_size) continue;
        out.push_back({i, u, v, n.destination});
    }
    return out;
}

cv::Mat prepare_map(const cv::Mat& bgr, const CropOptions& o) {
    cv::Mat rgb;
    if (bgr.channels() == 1) cv::cvtColor(bgr, rgb, cv::COLOR_GRAY2RGB);
    else if (bgr.channels() == 4) cv::cvtColor(bgr, rgb, cv::COLOR_BGRA2RGB);
    else cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    const double f = o.map_per_input();
    cv::Mat small;
    if (f > 1.0) {
        const int w = std::max(1, static_cast<int>(std::lround(rgb.cols / f)));
        const int h = std::max(1, static_cast<int>(std::lround(rgb.rows / f)));
        cv::resize(rgb, small, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    } else {
        small = rgb;
    }
    cv::Mat out;
    small.convertTo(out, CV_32FC3, 1.0 / 255.0);
    return out;
}

torch::Tensor render_input(const cv::Mat& prepared, const NodePoint& center, const std::vector<Neighbour>& nbrs,
                           const CropOptions& o, const CropTransform& t) {
    const int s = o.input_size;
    // The prepared map is scaled by sx, sy relative to the original map.
    auto m = map_to_input(center, o, t);
    const double f = o.map_per_input();
    // Compose: prepared pixel p' = p / f_eff  =>  input = M * (p' * f_eff).
    const double fx = f > 1.0 ? f : 1.0;
    cv::Matx23d mp(m(0, 0) * fx, m(0, 1) * fx, m(0, 2), m(1, 0) * fx, m(1, 1) * fx, m(1, 2));
    // Pixel centres: prepared pixel j covers original [j*f, (j+1)*f), centre (j+0.5)*f - 0.5.
    if (f > 1.0) {
        const double off = 0.5 * f - 0.5;
        mp(0, 2) += m(0, 0) * off + m(0, 1) * off;
        mp(1, 2) += m(1, 0) * off + m(1, 1) * off;
    }
    cv::Mat crop;
    cv::warpAffine(prepared, crop, cv::Mat(mp), cv::Size(s, s), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
    auto rgb = torch::from_blob(crop.data, {s, s, 3}, torch::kFloat32).permute({2, 0, 1});
    const auto k = static_cast<int64_t>(o.k);
    auto draw = [&](const Neighbour& n) {
        cv::Mat ch = cv::Mat::zeros(s, s, CV_32F);
        // Sub-pixel disc: cv::circle with shift bits keeps the rasterisation centred.
        const int shift = 4;
        const double one = 1 << shift;
        cv::circle(ch, cv::Point(static_cast<int>(std::lround(n.u * one)), static_cast<int>(std::lround(n.v * one))),
                   static_cast<int>(std::lround(o.mark_radius * one)), cv::Scalar(n.destination ? 0.5 : 1.0), cv::FILLED,
                   cv::LINE_8, shift);
        return torch::from_blob(ch.data, {s, s}, torch::kFloat32).clone();
    };
    if (nbrs.size() > static_cast<std::size_t>(o.k)) throw std::invalid_argument("render_input: more than K neighbours");
    if (o.encoding == Encoding::stacked) {
        auto out = torch::zeros({3 + k, s, s});
        out.slice(0, 0, 3).copy_(rgb);
        for (std::size_t i = 0; i < nbrs.size(); ++i) out[3 + static_cast<int64_t>(i)].copy_(draw(nbrs[i]));
        return out;
    }
    auto out = torch::zeros({k, 4, s, s});
    for (std::size_t i = 0; i < nbrs.size(); ++i) {
        out[static_cast<int64_t>(i)].slice(0, 0, 3).copy_(rgb);
        out[static_cast<int64_t>(i)][3].copy_(draw(nbrs[i]));
    }
    return out;
}

}  // namespace sam::edges
