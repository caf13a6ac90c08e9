#include "sam/train/sampler.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <opencv2/imgproc.hpp>

namespace sam::train {

namespace {
double nearest_distance(const std::vector<cv::Point2d>& points, cv::Point2d p) {
    double best = 1e300;
    for (const auto& q : points) best = std::min(best, std::hypot(q.x - p.x, q.y - p.y));
    return best;
}

// Pixels unlike the map's background (median grey): ink of a sketch, roads of a satellite map.
std::vector<cv::Point> structure_pixels(const cv::Mat& image) {
    cv::Mat grey;
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    std::vector<uchar> v(grey.begin<uchar>(), grey.end<uchar>());
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    const int median = v[v.size() / 2];
    std::vector<cv::Point> out;
    for (int r = 0; r < grey.rows; r += 2)
        for (int c = 0; c < grey.cols; c += 2)
            if (std::abs(grey.at<uchar>(r, c) - median) > 40) out.emplace_back(c, r);
    return out;
}
}  // namespace

std::vector<Sample> sample_points(const std::vector<TrainingMap>& maps, const SamplerOptions& o, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<Sample> out;
    for (std::size_t m = 0; m < maps.size(); ++m)
        for (const auto& c : maps[m].changepoints)
            for (int k = 0; k < o.positives_per_changepoint; ++k) {
                // Uniform in the disc: radius ~ sqrt(u).
                const double r = o.positive_radius * std::sqrt(unit(rng)), a = 2 * std::numbers::pi * unit(rng);
                out.push_back({static_cast<int>(m), {c.x + r * std::cos(a), c.y + r * std::sin(a)}, 1});
            }
    const double margin = o.margin();
    for (std::size_t m = 0; m < maps.size(); ++m) {
        const auto& map = maps[m];
        const int wanted = static_cast<int>(std::lround(o.negative_ratio * o.positives_per_changepoint *
                                                        static_cast<double>(map.changepoints.size())));
        const auto structure = structure_pixels(map.image);
        const double w = map.image.cols, h = map.image.rows;
        int made = 0;
        for (int attempt = 0; made < wanted && attempt < 200 * wanted + 1000; ++attempt) {
            const double kind = unit(rng);
            cv::Point2d p;
            if (kind < o.hard_fraction && !map.changepoints.empty()) {
                const auto& c = map.changepoints[static_cast<std::size_t>(unit(rng) * map.changepoints.size()) % map.changepoints.size()];
                const double r = margin + o.hard_width * unit(rng), a = 2 * std::numbers::pi * unit(rng);
                p = {c.x + r * std::cos(a), c.y + r * std::sin(a)};
            } else if (kind < o.hard_fraction + o.route_fraction && !map.routes.empty()) {
                const auto& [a, b] = map.routes[static_cast<std::size_t>(unit(rng) * map.routes.size()) % map.routes.size()];
                const double t = unit(rng);
                p = a + t * (b - a) + cv::Point2d(o.route_jitter * (2 * unit(rng) - 1), o.route_jitter * (2 * unit(rng) - 1));
            } else if (kind < o.hard_fraction + o.route_fraction + o.structure_fraction && !structure.empty()) {
                const auto& s = structure[static_cast<std::size_t>(unit(rng) * structure.size()) % structure.size()];
                p = {s.x + 2 * unit(rng) - 1, s.y + 2 * unit(rng) - 1};
            } else {
                p = {unit(rng) * (w - 1), unit(rng) * (h - 1)};
            }
            if (p.x < 0 || p.y < 0 || p.x > w - 1 || p.y > h - 1) continue;
            if (nearest_distance(map.changepoints, p) < margin) continue;
            out.push_back({static_cast<int>(m), p, 0});
            ++made;
        }
    }
    return out;
}

}  // namespace sam::train
