#include "raster.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "geom.hpp"

namespace sam::synth::raster {

std::vector<Vec2> to_pixels(const std::vector<Vec2>& world, const Transform& T, bool closed, double step_px) {
    std::vector<Vec2> out;
    if (world.empty()) return out;
    if (!T.warped()) {
        for (const auto& p : world) out.push_back(T.to_pixel(p));
        return out;
    }
    const std::size_t n = world.size();
    const std::size_t segs = closed ? n : n - 1;
    for (std::size_t i = 0; i < segs; ++i) {
        const Vec2& a = world[i];
        const Vec2& b = world[(i + 1) % n];
        const int k = std::max(1, static_cast<int>(std::ceil((b - a).norm() * T.scale() / step_px)));
        for (int q = 0; q < k; ++q) out.push_back(T.to_pixel(a + (b - a) * (static_cast<double>(q) / k)));
    }
    if (!closed) out.push_back(T.to_pixel(world.back()));
    return out;
}

std::vector<cv::Point> fixed(const std::vector<Vec2>& px) {
    std::vector<cv::Point> out;
    out.reserve(px.size());
    for (const auto& p : px) out.push_back(fixed(p));
    return out;
}

void fill(cv::Mat& img, const std::vector<Vec2>& px, const cv::Scalar& colour, int line_type) {
    if (px.size() < 3) return;
    const auto pts = fixed(px);
    const cv::Point* p = pts.data();
    const int n = static_cast<int>(pts.size());
    cv::fillPoly(img, &p, &n, 1, colour, line_type, kShift);
}

void fill_many(cv::Mat& img, const std::vector<std::vector<Vec2>>& px, const cv::Scalar& colour, int line_type) {
    std::vector<std::vector<cv::Point>> pts;
    for (const auto& p : px) if (p.size() >= 3) pts.push_back(fixed(p));
    if (!pts.empty()) cv::fillPoly(img, pts, colour, line_type, kShift);
}

void polyline(cv::Mat& img, const std::vector<Vec2>& px, bool closed, const cv::Scalar& colour, int thickness, int line_type) {
    if (px.size() < 2) return;
    std::vector<std::vector<cv::Point>> pts{fixed(px)};
    cv::polylines(img, pts, closed, colour, std::max(1, thickness), line_type, kShift);
}

std::vector<Vec2> circle(const Vec2& c, double r, int n) {
    std::vector<Vec2> out;
    for (int i = 0; i < n; ++i) {
        const double a = 2 * std::numbers::pi * i / n;
        out.push_back(c + r * Vec2(std::cos(a), std::sin(a)));
    }
    return out;
}

namespace {

double end_extension(const World& w, const std::vector<int>& deg, int c, bool at_b, double width_scale) {
    const Corridor& cc = w.corridors[static_cast<std::size_t>(c)];
    const int j = at_b ? cc.b : cc.a;
    if (deg[static_cast<std::size_t>(j)] == 1) {
        // Roads leaving the map run on past the border; indoor ends are closed (or open exits
        // drawn by the renderer).
        return (w.kind == WorldKind::outdoor && w.junctions[static_cast<std::size_t>(j)].exit) ? cc.width * 2 : 0.0;
    }
    const Vec2 u = arm_direction(w, c, j);
    double ext = 0;
    for (std::size_t o = 0; o < w.corridors.size(); ++o) {
        const Corridor& oc = w.corridors[o];
        for (int e = 0; e < 2; ++e) {
            if ((e == 0 ? oc.a : oc.b) != j || (static_cast<int>(o) == c && (e == 1) == at_b)) continue;
            const Vec2 v = arm_direction(w, static_cast<int>(o), j);
            ext = std::max(ext, oc.width * width_scale / 2 * std::abs(geom::cross(u, v)));
        }
    }
    return ext;
}

}  // namespace

std::vector<std::vector<Vec2>> corridor_pieces(const World& w, int c, double width_scale) {
    const auto deg = junction_degrees(w);
    const Corridor& cc = w.corridors[static_cast<std::size_t>(c)];
    const double hw = cc.width * width_scale / 2;
    const double ea = end_extension(w, deg, c, false, width_scale);
    const double eb = end_extension(w, deg, c, true, width_scale);
    std::vector<std::vector<Vec2>> out;
    for (std::size_t i = 0; i + 1 < cc.line.size(); ++i) {
        Vec2 p0 = cc.line[i], p1 = cc.line[i + 1];
        const Vec2 t = (p1 - p0).normalized();
        const Vec2 n = geom::perp(t);
        if (i == 0) p0 -= t * ea;
        if (i + 2 == cc.line.size()) p1 += t * eb;
        out.push_back({p0 - n * hw, p1 - n * hw, p1 + n * hw, p0 + n * hw});
        if (i > 0) out.push_back(circle(cc.line[i], hw, 16));
    }
    for (int j : {cc.a, cc.b}) {
        if (deg[static_cast<std::size_t>(j)] < 3) continue;
        double wmin = 1e9;
        for (const auto& o : w.corridors) if (o.a == j || o.b == j) wmin = std::min(wmin, o.width);
        out.push_back(circle(w.junctions[static_cast<std::size_t>(j)].p, wmin * width_scale / 2, 16));
    }
    return out;
}

std::vector<Vec2> door_opening(const World& w, const Door& d) {
    const Corridor& cc = w.corridors[static_cast<std::size_t>(d.corridor)];
    const Vec2 c = polyline_point(cc.line, d.s);
    const Vec2 t = polyline_tangent(cc.line, d.s);
    const Vec2 n = geom::perp(t) * d.side;
    const double depth = cc.width / 2 + w.wall + 0.4;
    return {c - t * (d.width / 2), c + t * (d.width / 2), c + t * (d.width / 2) + n * depth, c - t * (d.width / 2) + n * depth};
}

std::vector<Vec2> extent_points(const World& w) {
    std::vector<Vec2> pts;
    for (std::size_t c = 0; c < w.corridors.size(); ++c)
        for (const auto& piece : corridor_pieces(w, static_cast<int>(c)))
            for (const auto& p : piece) pts.push_back(p);
    for (const auto& r : w.rooms) for (const auto& p : r.poly) pts.push_back(p);
    return pts;
}

cv::Mat free_mask(const World& w, const Transform& T, cv::Size size, const FreeOptions& o) {
    cv::Mat mask(size, CV_8UC1, cv::Scalar(0));
    std::vector<std::vector<Vec2>> polys;
    for (std::size_t c = 0; c < w.corridors.size(); ++c)
        for (const auto& piece : corridor_pieces(w, static_cast<int>(c))) polys.push_back(to_pixels(piece, T, true));
    if (o.rooms) {
        for (const auto& r : w.rooms)
            if (r.door >= 0 || o.doorless_rooms) polys.push_back(to_pixels(r.poly, T, true));
        for (const auto& d : w.doors) polys.push_back(to_pixels(door_opening(w, d), T, true));
    }
    for (const auto& p : polys) fill(mask, p, cv::Scalar(255));
    return mask;
}

}  // namespace sam::synth::raster
