#include "draw_util.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "geom.hpp"
#include "raster.hpp"

namespace sam::synth::draw {

void stroke(cv::Mat& img, const std::vector<Vec2>& in, bool closed, const PenStyle& pen, Rng& rng) {
    if (in.size() < 2) return;
    // Resample every ~4 px so that the wobble is smooth.
    std::vector<Vec2> pts;
    const std::size_t n = in.size();
    const std::size_t segs = closed ? n : n - 1;
    for (std::size_t i = 0; i < segs; ++i) {
        const Vec2& a = in[i];
        const Vec2& b = in[(i + 1) % n];
        const int k = std::max(1, static_cast<int>((b - a).norm() / 4.0));
        for (int q = 0; q < k; ++q) pts.push_back(a + (b - a) * (static_cast<double>(q) / k));
    }
    pts.push_back(closed ? in.front() : in.back());
    const double l1 = rng.uniform(40, 160), l2 = rng.uniform(15, 40);
    const double p1 = rng.uniform(0, 6.3), p2 = rng.uniform(0, 6.3);
    const double a1 = pen.wobble * rng.uniform(0.5, 1.0), a2 = pen.wobble * rng.uniform(0.1, 0.4);
    std::vector<Vec2> wob(pts.size());
    double s = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        if (i > 0) s += (pts[i] - pts[i - 1]).norm();
        const Vec2 d = (pts[std::min(i + 1, pts.size() - 1)] - pts[i > 0 ? i - 1 : 0]);
        const Vec2 nrm = d.norm() > 1e-9 ? Vec2(geom::perp(d.normalized())) : Vec2(0, 0);
        const double off = a1 * std::sin(2 * std::numbers::pi * s / l1 + p1) + a2 * std::sin(2 * std::numbers::pi * s / l2 + p2);
        wob[i] = pts[i] + nrm * off;
    }
    // Chunks of varying pen pressure.
    std::size_t i = 0;
    while (i + 1 < wob.size()) {
        const std::size_t len = static_cast<std::size_t>(rng.integer(5, 16));
        const std::size_t j = std::min(wob.size() - 1, i + len);
        std::vector<Vec2> chunk(wob.begin() + static_cast<long>(i), wob.begin() + static_cast<long>(j) + 1);
        const int t = std::max(1, static_cast<int>(std::lround(pen.thickness + rng.uniform(-pen.thickness_jitter, pen.thickness_jitter))));
        raster::polyline(img, chunk, false, pen.colour, t, cv::LINE_AA);
        i = j;
    }
}

void hatch(cv::Mat& img, const cv::Mat& mask, const cv::Rect& roi_in, double angle, double spacing, const PenStyle& pen,
           Rng& rng) {
    const cv::Rect roi = roi_in & cv::Rect(0, 0, img.cols, img.rows);
    if (roi.width <= 2 || roi.height <= 2) return;
    cv::Mat layer(roi.size(), CV_8UC1, cv::Scalar(0));
    const Vec2 dir(std::cos(angle), std::sin(angle));
    const Vec2 nrm = geom::perp(dir);
    const Vec2 c(roi.width / 2.0, roi.height / 2.0);
    const double r = std::hypot(roi.width, roi.height) / 2 + 2;
    PenStyle p = pen;
    p.wobble = pen.wobble * 0.7;
    for (double d = -r + rng.uniform(0, spacing); d < r; d += spacing * rng.uniform(0.8, 1.2)) {
        const double a = rng.uniform(-0.04, 0.04);
        const Vec2 dd = geom::rotate(dir, a);
        const Vec2 m = c + nrm * d;
        stroke(layer, {m - dd * r, m + dd * r}, false, {p.thickness, p.thickness_jitter, p.wobble, cv::Scalar(255)}, rng);
    }
    cv::Mat m = mask(roi);
    cv::Mat sel;
    cv::bitwise_and(layer, m, sel);
    cv::Mat sub = img(roi);
    blend(sub, sel, pen.colour);
}

void blend(cv::Mat& img, const cv::Mat& coverage, const cv::Scalar& colour) {
    for (int y = 0; y < img.rows; ++y) {
        auto* row = img.ptr<cv::Vec3b>(y);
        const auto* a = coverage.ptr<unsigned char>(y);
        for (int x = 0; x < img.cols; ++x) {
            if (!a[x]) continue;
            const double f = a[x] / 255.0;
            for (int ch = 0; ch < 3; ++ch)
                row[x][ch] = static_cast<unsigned char>(std::lround(row[x][ch] * (1 - f) + colour[ch] * f));
        }
    }
}

void squiggle(cv::Mat& img, const Vec2& a, const Vec2& b, const Vec2& out, double amplitude, const PenStyle& pen, Rng& rng) {
    const double len = (b - a).norm();
    const int teeth = std::max(4, static_cast<int>(len / rng.uniform(3.5, 6.0)));
    std::vector<Vec2> pts;
    for (int i = 0; i <= 2 * teeth; ++i) {
        const double t = static_cast<double>(i) / (2 * teeth);
        const double off = (i % 2 == 1) ? amplitude * rng.uniform(0.6, 1.1) : rng.uniform(-0.5, 0.8);
        pts.push_back(a + (b - a) * t + out * off);
    }
    PenStyle p = pen;
    p.wobble = 0.3;
    stroke(img, pts, false, p, rng);
}

void centred_text(cv::Mat& img, const std::string& text, const Vec2& c, double max_width, int font, double min_scale,
                  double max_scale, const cv::Scalar& colour, int thickness) {
    int base = 0;
    const cv::Size s1 = cv::getTextSize(text, font, 1.0, thickness, &base);
    const double scale = std::clamp(max_width / std::max(1, s1.width), min_scale, max_scale);
    const cv::Size s = cv::getTextSize(text, font, scale, thickness, &base);
    cv::putText(img, text, cv::Point(static_cast<int>(c.x() - s.width / 2.0), static_cast<int>(c.y() + s.height / 2.0)), font,
                scale, colour, thickness, cv::LINE_AA);
}

}  // namespace sam::synth::draw
