#include "sam/train/augment.hpp"

#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

namespace sam::train {

cv::Mat extract_patch(const nodes::ScaledMap& map, cv::Point2d p, int patch, const AugmentOptions& o,
                      std::mt19937_64& rng, bool augment) {
    const cv::Point2d q = map.to_scaled(p.x, p.y);
    const double c = (patch - 1) / 2.0;
    cv::Mat out;
    if (!augment) {
        const int x = static_cast<int>(std::lround(q.x)), y = static_cast<int>(std::lround(q.y));
        cv::Matx23d m(1, 0, x - c, 0, 1, y - c);
        cv::warpAffine(map.image, out, m, cv::Size(patch, patch), cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                       cv::BORDER_CONSTANT, cv::Scalar::all(0));
        return out;
    }
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double angle = o.rotate ? 2 * std::numbers::pi * unit(rng) : 0.0;
    const double scale = o.min_scale + (o.max_scale - o.min_scale) * unit(rng);
    const double flip = o.flip && unit(rng) < 0.5 ? -1.0 : 1.0;
    // Patch pixel (u, v) samples the map at q + A (u - c, v - c): A = R(angle) F / scale, so a
    // content scale below 1 shows more of the map, smaller.
    const double ca = std::cos(angle) / scale, sa = std::sin(angle) / scale;
    const double a00 = ca * flip, a01 = -sa, a10 = sa * flip, a11 = ca;
    cv::Matx23d m(a00, a01, q.x - a00 * c - a01 * c, a10, a11, q.y - a10 * c - a11 * c);
    cv::warpAffine(map.image, out, m, cv::Size(patch, patch), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_CONSTANT, cv::Scalar::all(0));
    if (o.jitter > 0) {
        const double contrast = 1 + o.jitter * (2 * unit(rng) - 1);
        const double brightness = 255 * o.jitter * (2 * unit(rng) - 1) * 0.5;
        cv::Matx33f t = cv::Matx33f::zeros();
        for (int k = 0; k < 3; ++k) t(k, k) = static_cast<float>(contrast * (1 + 0.5 * o.jitter * (2 * unit(rng) - 1)));
        cv::Mat f;
        out.convertTo(f, CV_32FC3);
        cv::transform(f, f, t);
        f += cv::Scalar::all(brightness);
        f.convertTo(out, CV_8UC3);  // saturates to [0, 255]
    }
    return out;
}

}  // namespace sam::train
