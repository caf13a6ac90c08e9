// Satellite-like rendering of an outdoor world.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "geom.hpp"
#include "raster.hpp"
#include "sam/error.hpp"
#include "sam/synth/render.hpp"

namespace sam::synth {

namespace {

constexpr double pi = std::numbers::pi;

// Smooth noise in [-1, 1]-ish: a random grid of (h/cell x w/cell) values resized up.
cv::Mat value_noise(Rng& rng, cv::Size size, int cell, int channels) {
    const int gw = std::max(2, size.width / cell + 2), gh = std::max(2, size.height / cell + 2);
    cv::Mat small(gh, gw, CV_32FC(channels));
    for (int y = 0; y < gh; ++y) {
        float* row = small.ptr<float>(y);
        for (int x = 0; x < gw * channels; ++x) row[x] = static_cast<float>(rng.uniform(-1.0, 1.0));
    }
    cv::Mat big;
    cv::resize(small, big, size, 0, 0, cv::INTER_CUBIC);
    return big;
}

cv::Scalar jitter(Rng& rng, const cv::Scalar& c, double amount) {
    return cv::Scalar(std::clamp(c[0] + rng.uniform(-amount, amount), 0.0, 255.0),
                      std::clamp(c[1] + rng.uniform(-amount, amount), 0.0, 255.0),
                      std::clamp(c[2] + rng.uniform(-amount, amount), 0.0, 255.0));
}

std::vector<Vec2> convex_hull(const std::vector<Vec2>& pts) {
    std::vector<cv::Point2f> in, out;
    for (const auto& p : pts) in.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
    cv::convexHull(in, out);
    std::vector<Vec2> hull;
    for (const auto& p : out) hull.emplace_back(p.x, p.y);
    return hull;
}

}  // namespace

Rendering render_satellite(const World& w, std::uint64_t seed, const RenderOptions& o) {
    if (w.kind != WorldKind::outdoor) throw Error("synth: satellite images are rendered from outdoor worlds");
    Rng rng(Rng::mix(seed, 31));
    const GroundTruth gt = derive_ground_truth(w);
    // About 0.45-1.0 px per metre, like the reference crops (roads 5-12 px wide).
    const double s = std::min(1.0, o.long_side * rng.uniform(0.55, 1.0) / std::max(w.width, w.height));
    int W = static_cast<int>(std::ceil(w.width * s)), H = static_cast<int>(std::ceil(w.height * s));
    Rendering r;
    r.type = MapType::satellite;
    r.transform = Transform::north_up(s, w.height);
    const Transform& T = r.transform;
    // Roads have no doors to leave out. When the ground truth breaks the rules, the image
    // first gains a row and a column (the world's extent, up to ceil(), then lies inside it
    // even by the validator's half-pixel rule: a road end where a road leaves the map at a
    // shallow angle), then the node gap is halved down to 0.
    const double fs = std::min(1.0, o.long_side / 1000.0);
    PlaceOptions po;
    po.min_gap_px = 4.0 * fs;
    po.image_width = W;
    po.image_height = H;
    for (int round = 0;; ++round) {
        try {
            r.gt = place_ground_truth(gt, w, T, po);
            if (round > 0) {
                r.retry.rounds = round;
                r.retry.added_px = po.image_width - W;
                if (po.min_gap_px < 4.0 * fs) r.retry.min_gap_px = po.min_gap_px;
            }
            break;
        } catch (const PlacementError& e) {
            if (po.image_width == W) {
                ++po.image_width;
                ++po.image_height;
            } else if (po.min_gap_px > 0.0) {
                po.min_gap_px = po.min_gap_px > 0.5 ? po.min_gap_px / 2 : 0.0;
            } else {
                throw Error(std::string("synth: cannot lay out the map: ") + e.what());
            }
        }
    }
    W = po.image_width;
    H = po.image_height;
    const cv::Size size(W, H);
    auto& props = r.gt.sam.props();
    props.image_width = W;
    props.image_height = H;
    props.map_type = "satellite";
    if (o.layout_only) return r;
    r.free_mask = raster::free_mask(w, T, size, {false, false});
    auto P = [&](const Vec2& p) { return T.to_pixel(p); };
    auto poly_px = [&](const std::vector<Vec2>& poly) { return raster::to_pixels(poly, T, true); };

    // Ground: a base tone, large patches of other land cover, smooth noise.
    static const cv::Scalar grounds[] = {{60, 85, 70}, {95, 120, 125}, {80, 100, 105}, {55, 80, 62}, {120, 140, 150}};
    const cv::Scalar ground = jitter(rng, grounds[rng.integer(0, 4)], 12);
    cv::Mat img(size, CV_8UC3, ground);
    const int patches = rng.integer(12, 35);
    static const cv::Scalar covers[] = {{45, 75, 50}, {150, 165, 175}, {105, 130, 140}, {40, 65, 45}, {165, 175, 185}, {85, 110, 105}};
    for (int i = 0; i < patches; ++i) {
        const Vec2 c(rng.uniform(0, w.width), rng.uniform(0, w.height));
        const auto poly = geom::oriented_rect(c, geom::rotate(Vec2(1, 0), rng.uniform(0, pi)), rng.uniform(30, 150), rng.uniform(20, 100));
        raster::fill(img, poly_px(poly), jitter(rng, covers[rng.integer(0, 5)], 10), cv::LINE_AA);
    }
    // Water.
    const cv::Scalar water_c = jitter(rng, cv::Scalar(95, 85, 45), 15);
    for (const auto& poly : w.water) {
        const auto px = poly_px(poly);
        raster::polyline(img, px, true, jitter(rng, cv::Scalar(150, 170, 170), 10), std::max(2, static_cast<int>(6 * s)));
        raster::fill(img, px, water_c, cv::LINE_AA);
    }
    // Plots (concrete / gravel pads) around buildings.
    for (const auto& b : w.buildings) {
        if (!rng.chance(0.55)) continue;
        geom::Box bb;
        bb.add(b.poly);
        const Vec2 c = (Vec2(bb.x0, bb.y0) + Vec2(bb.x1, bb.y1)) / 2;
        std::vector<Vec2> pad;
        const double g = rng.uniform(3.0, 9.0);
        for (const auto& p : b.poly) pad.push_back(p + (p - c).normalized() * g);
        const int v = rng.integer(140, 200);
        raster::fill(img, poly_px(pad), jitter(rng, cv::Scalar(v - 8, v, v + 4), 5), cv::LINE_AA);
    }
    // Roads: kerb, asphalt, lane marks, a few cars.
    const int asphalt = rng.integer(85, 150);
    const cv::Scalar asphalt_c(asphalt + rng.integer(0, 10), asphalt, asphalt - rng.integer(0, 8));
    const cv::Scalar kerb_c = jitter(rng, cv::Scalar(165, 170, 170), 15);
    for (std::size_t c = 0; c < w.corridors.size(); ++c) {
        const double ws = (w.corridors[c].width + 2.0) / w.corridors[c].width;
        for (const auto& piece : raster::corridor_pieces(w, static_cast<int>(c), ws)) raster::fill(img, poly_px(piece), kerb_c, cv::LINE_AA);
    }
    for (std::size_t c = 0; c < w.corridors.size(); ++c)
        for (const auto& piece : raster::corridor_pieces(w, static_cast<int>(c))) raster::fill(img, poly_px(piece), asphalt_c, cv::LINE_AA);
    const cv::Scalar mark_c(rng.integer(190, 235), rng.integer(200, 235), rng.integer(200, 240));
    const int mark_t = std::max(1, static_cast<int>(std::lround(0.18 * s)));
    const auto deg = junction_degrees(w);
    for (const auto& cc : w.corridors) {
        if (cc.width < 8.5) continue;
        const double len = polyline_length(cc.line);
        // Keep the marks out of junction areas.
        const double m0 = deg[static_cast<std::size_t>(cc.a)] > 1 ? cc.width * 1.2 : 0.0;
        const double m1 = len - (deg[static_cast<std::size_t>(cc.b)] > 1 ? cc.width * 1.2 : 0.0);
        const double on = cc.main ? 1e9 : 3.0, off = cc.main ? 0.0 : 6.0;
        const std::vector<double> offsets = cc.main ? std::vector<double>{-0.6, 0.6} : std::vector<double>{0.0};
        for (double lat : offsets) {
            for (double sd = m0; sd < m1; sd += on + off) {
                const double e = std::min(m1, sd + on);
                std::vector<Vec2> dash;
                for (double q = sd; q <= e; q += 4.0) dash.push_back(P(polyline_point(cc.line, q) + geom::perp(polyline_tangent(cc.line, q)) * lat));
                dash.push_back(P(polyline_point(cc.line, e) + geom::perp(polyline_tangent(cc.line, e)) * lat));
                raster::polyline(img, dash, false, mark_c, mark_t, cv::LINE_AA);
            }
        }
        // Cars.
        for (double sd = m0 + rng.uniform(5, 40); sd < m1 - 5; sd += rng.uniform(15, 80)) {
            const Vec2 t = polyline_tangent(cc.line, sd);
            const Vec2 p = polyline_point(cc.line, sd) + geom::perp(t) * (cc.width / 4) * (rng.chance(0.5) ? 1 : -1);
            static const cv::Scalar cars[] = {{240, 240, 240}, {30, 30, 30}, {160, 160, 160}, {40, 40, 170}, {150, 80, 30}};
            raster::fill(img, poly_px(geom::oriented_rect(p, t, 2.2, 0.9)), cars[rng.integer(0, 4)], cv::LINE_AA);
        }
    }
    // Shadows (trees and buildings) into one mask, then roofs and canopies.
    const double sun = rng.uniform(0, 2 * pi);
    const Vec2 sun_dir(std::cos(sun), std::sin(sun));
    const double shadow_k = rng.uniform(0.08, 0.25);
    cv::Mat shadow(size, CV_8UC1, cv::Scalar(0));
    for (const auto& b : w.buildings) {
        std::vector<Vec2> pts = b.poly;
        for (const auto& p : b.poly) pts.push_back(p + sun_dir * b.height * shadow_k + (b.occluder ? b.lean * 0.0 : Vec2(0, 0)));
        raster::fill(shadow, poly_px(convex_hull(pts)), cv::Scalar(255), cv::LINE_AA);
    }
    for (const auto& t : w.trees) raster::fill(shadow, poly_px(raster::circle(t.p + sun_dir * t.radius * 0.9, t.radius, 10)), cv::Scalar(255), cv::LINE_AA);
    {
        const double dim = rng.uniform(0.45, 0.65);
        for (int y = 0; y < H; ++y) {
            auto* row = img.ptr<cv::Vec3b>(y);
            const auto* m = shadow.ptr<unsigned char>(y);
            for (int x = 0; x < W; ++x) {
                if (!m[x]) continue;
                const double f = 1.0 - (1.0 - dim) * m[x] / 255.0;
                for (int ch = 0; ch < 3; ++ch) row[x][ch] = static_cast<unsigned char>(row[x][ch] * f);
            }
        }
    }
    // Mostly grey and white industrial roofs, some blue, brick and green ones.
    static const cv::Scalar roofs[] = {{175, 175, 172}, {215, 218, 220}, {160, 125, 90}, {85, 95, 150}, {120, 120, 118}, {140, 150, 125}};
    for (const auto& t : w.trees) {
        const cv::Scalar leaf = jitter(rng, cv::Scalar(45, 95, 55), 12);
        raster::fill(img, poly_px(raster::circle(t.p, t.radius, 12)), leaf, cv::LINE_AA);
        raster::fill(img, poly_px(raster::circle(t.p + Vec2(-0.3, 0.3) * t.radius, t.radius * 0.5, 8)), leaf + cv::Scalar(15, 25, 15), cv::LINE_AA);
    }
    for (const auto& b : w.buildings) {
        const cv::Scalar roof = jitter(rng, roofs[b.roof % 6], 14);
        std::vector<Vec2> top = b.poly;
        if (b.occluder) {
            // Off-nadir view: the roof of a tall building leans over the junction beside it.
            for (auto& p : top) p += b.lean;
            std::vector<Vec2> all = b.poly;
            all.insert(all.end(), top.begin(), top.end());
            raster::fill(img, poly_px(convex_hull(all)), roof * 0.6, cv::LINE_AA);
        }
        const auto px = poly_px(top);
        raster::fill(img, px, roof, cv::LINE_AA);
        raster::polyline(img, px, true, roof * 0.7, 1, cv::LINE_AA);
        // Roof detail: a ridge, corrugation or rooftop units.
        const Vec2 e0 = top[1] - top[0], e1 = top[3] - top[0];
        const bool long0 = e0.norm() >= e1.norm();
        const Vec2 along = long0 ? e0 : e1, across = long0 ? e1 : e0;
        const int kind = rng.integer(0, 2);
        if (kind == 0) {
            raster::polyline(img, {P(top[0] + across / 2), P(top[0] + across / 2 + along)}, false, roof * 0.8, 1, cv::LINE_AA);
        } else if (kind == 1 && across.norm() * s > 12) {
            const int n = static_cast<int>(across.norm() / 2.5);
            for (int i = 1; i < n; ++i) {
                const Vec2 a = top[0] + across * (static_cast<double>(i) / n);
                raster::polyline(img, {P(a), P(a + along)}, false, roof * 0.9, 1, cv::LINE_AA);
            }
        } else {
            const int n = rng.integer(1, 4);
            for (int i = 0; i < n; ++i) {
                const Vec2 c = top[0] + along * rng.uniform(0.2, 0.8) + across * rng.uniform(0.2, 0.8);
                raster::fill(img, poly_px(geom::oriented_rect(c, along.normalized(), rng.uniform(1.0, 3.0), rng.uniform(1.0, 2.5))), roof * 0.75, cv::LINE_AA);
            }
        }
    }
    // Camera: blur, colour jitter, sensor noise.
    cv::GaussianBlur(img, img, cv::Size(0, 0), rng.uniform(0.4, 0.9));
    {
        cv::Mat f;
        img.convertTo(f, CV_32FC3);
        const cv::Mat n1 = value_noise(rng, size, 96, 3), n2 = value_noise(rng, size, 3, 1);
        const double a1 = rng.uniform(5, 12), a2 = rng.uniform(4, 9);
        const double desat = rng.uniform(0.15, 0.45);
        const double contrast = rng.uniform(0.85, 1.15), bright = rng.uniform(-15, 15);
        const double g[3] = {rng.uniform(0.95, 1.04), rng.uniform(0.96, 1.04), rng.uniform(0.96, 1.05)};
        for (int y = 0; y < H; ++y) {
            auto* row = f.ptr<cv::Vec3f>(y);
            const auto* r1 = n1.ptr<cv::Vec3f>(y);
            const auto* r2 = n2.ptr<float>(y);
            for (int x = 0; x < W; ++x) {
                const double grey = (row[x][0] + row[x][1] + row[x][2]) / 3.0;
                for (int ch = 0; ch < 3; ++ch) {
                    const double c = row[x][ch] * (1 - desat) + grey * desat;
                    const double v = (c - 128.0) * contrast + 128.0 + bright + a1 * r1[x][ch] + a2 * r2[x];
                    row[x][ch] = static_cast<float>(v * g[ch]);
                }
            }
        }
        f.convertTo(img, CV_8UC3);
    }
    // Per-pixel grain from the generator's raw bits (8 values per draw).
    for (int y = 0; y < H; ++y) {
        auto* row = img.ptr<unsigned char>(y);
        std::uint64_t bits = 0;
        for (int x = 0; x < W * 3; ++x) {
            if (x % 8 == 0) bits = rng.next();
            const int d = static_cast<int>((bits >> ((x % 8) * 8)) & 0xFF) % 9 - 4;
            row[x] = static_cast<unsigned char>(std::clamp(row[x] + d, 0, 255));
        }
    }
    r.image = img;
    return r;
}

}  // namespace sam::synth
