#include "floorplan_styles.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "draw_util.hpp"
#include "raster.hpp"

namespace sam::synth::styles {

namespace {

// Smooth noise in [-1, 1]: uniform per-pixel draws blurred at sigma px and normalised.
cv::Mat smooth_noise(cv::Size size, double sigma, Rng& rng) {
    cv::Mat n(size, CV_32F);
    for (int y = 0; y < n.rows; ++y) {
        auto* row = n.ptr<float>(y);
        for (int x = 0; x < n.cols; ++x) row[x] = static_cast<float>(rng.uniform(-1.0, 1.0));
    }
    cv::GaussianBlur(n, n, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
    double lo = 0, hi = 0;
    cv::minMaxLoc(n, &lo, &hi);
    const double m = std::max(std::abs(lo), std::abs(hi));
    if (m > 0) n *= 1.0 / m;
    return n;
}

cv::Mat disc(int r) { return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)); }

}  // namespace

void occupancy_grid(cv::Mat& image, const cv::Mat& free_mask, const cv::Mat& clutter_mask, double s, Rng& rng) {
    const cv::Size size = free_mask.size();
    // map_server writes 254 free, 0 occupied, 205 unknown; maps made with other tools or
    // thresholds differ (the real maps here have 128-230 for unknown).
    const int unknown = rng.integer(110, 215);
    const int free_v = rng.integer(235, 255);
    const int occ_v = rng.integer(0, 50);
    const int wall_px = rng.weighted({0.3, 0.35, 0.2, 0.15}) + 1;
    const cv::Scalar occ_c(occ_v, occ_v, occ_v), unknown_c(unknown, unknown, unknown);

    // The scanned free space: the free mask with its border eaten into by a pixel or two (never
    // grown: the walls between rooms and corridors are only a few pixels thick).
    cv::Mat free = free_mask.clone();
    {
        const cv::Mat n = smooth_noise(size, rng.uniform(1.0, 2.5), rng);
        cv::Mat shrunk;
        cv::erode(free_mask, shrunk, disc(rng.chance(0.5) ? 1 : 2));
        const float t = static_cast<float>(rng.uniform(0.2, 0.5));
        free.setTo(0, (n > t) & ~shrunk);
    }
    // Occupied: where the scan met a wall, a band along the free space's border, thicker in
    // places (a wall seen from both sides, shelves against it).
    cv::Mat occupied, thick;
    cv::dilate(free, occupied, disc(wall_px));
    cv::dilate(free, thick, disc(wall_px + 2));
    {
        const cv::Mat n = smooth_noise(size, rng.uniform(2.0, 5.0), rng);
        const float t = static_cast<float>(rng.uniform(0.2, 0.6));
        occupied |= thick & (n > t);
    }
    occupied &= ~free;
    // Gaps: stretches of wall the scan never saw (glass, dark surfaces) stay unknown.
    {
        const cv::Mat n = smooth_noise(size, rng.uniform(3.0, 8.0), rng);
        const float t = static_cast<float>(rng.uniform(0.55, 0.85));
        occupied.setTo(0, n > t);
    }
    image.create(size, CV_8UC3);
    image.setTo(unknown_c);
    image.setTo(cv::Scalar(free_v, free_v, free_v), free);
    image.setTo(occ_c, occupied);
    // Furniture in the rooms (clutter_mask): blobs of 0.2-1 m, solid black or, as a scan sees a
    // cupboard, a black rim round an unknown inside; many stand against the walls.
    const double room_area = static_cast<double>(cv::countNonZero(clutter_mask)) / (s * s);
    const int blobs = static_cast<int>(room_area * rng.uniform(0.02, 0.3));
    for (int i = 0, tries = 0; i < blobs && tries < blobs * 20; ++tries) {
        const int x = rng.integer(0, size.width - 1), y = rng.integer(0, size.height - 1);
        if (!clutter_mask.at<unsigned char>(y, x)) continue;
        ++i;
        const cv::Size axes(std::max(1, static_cast<int>(std::lround(rng.uniform(0.1, 0.5) * s))),
                            std::max(1, static_cast<int>(std::lround(rng.uniform(0.1, 0.5) * s))));
        const double angle = rng.uniform(0.0, 180.0);
        const bool rect = rng.chance(0.5), rim = rng.chance(0.4);
        // Drawn in its bounding box only (a few hundred blobs on a map of a megapixel).
        const int reach = static_cast<int>(std::ceil(std::hypot(axes.width, axes.height))) + 3;
        const cv::Rect box = cv::Rect(x - reach, y - reach, 2 * reach + 1, 2 * reach + 1) & cv::Rect(0, 0, size.width, size.height);
        const cv::Point at(x - box.x, y - box.y);
        cv::Mat blob(box.size(), CV_8UC1, cv::Scalar(0));
        if (rect) {
            cv::Point2f corners[4];
            cv::RotatedRect(cv::Point2f(static_cast<float>(x), static_cast<float>(y)),
                            cv::Size2f(static_cast<float>(2 * axes.width), static_cast<float>(2 * axes.height)),
                            static_cast<float>(angle)).points(corners);
            std::vector<cv::Point> pts(corners, corners + 4);
            for (auto& p : pts) p -= box.tl();
            cv::fillConvexPoly(blob, pts, cv::Scalar(255), cv::LINE_8);
        } else {
            cv::ellipse(blob, at, axes, angle, 0, 360, cv::Scalar(255), cv::FILLED, cv::LINE_8);
        }
        blob &= clutter_mask(box);
        cv::Mat sub = image(box);
        sub.setTo(occ_c, blob);
        if (rim) {
            cv::Mat inside;
            cv::erode(blob, inside, disc(1));
            sub.setTo(unknown_c, inside);
        }
    }
    // Small clutter anywhere in the free space away from its border (legs, bins, people), and
    // specks of sensor noise.
    cv::Mat inner;
    cv::erode(free, inner, disc(std::max(2, static_cast<int>(std::lround(0.4 * s)))));
    const double area = static_cast<double>(cv::countNonZero(inner));
    const int dots = static_cast<int>(area / (s * s) * rng.uniform(0.0, 0.25));
    for (int i = 0, tries = 0; i < dots && tries < dots * 20; ++tries) {
        const int x = rng.integer(0, size.width - 1), y = rng.integer(0, size.height - 1);
        if (!inner.at<unsigned char>(y, x)) continue;
        ++i;
        const int r = rng.integer(0, std::max(0, static_cast<int>(std::lround(0.12 * s))));
        cv::circle(image, cv::Point(x, y), r, occ_c, cv::FILLED, cv::LINE_8);
    }
    const int specks = static_cast<int>(size.area() * rng.uniform(0.0, 0.0008));
    for (int i = 0; i < specks; ++i) {
        const int x = rng.integer(0, size.width - 1), y = rng.integer(0, size.height - 1);
        const int v = rng.chance(0.5) ? occ_v : unknown;
        image.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<unsigned char>(v), static_cast<unsigned char>(v), static_cast<unsigned char>(v));
    }
}

void grid_lines(cv::Mat& image, const cv::Mat& mask, double angle, double spacing, bool cross, const cv::Scalar& colour) {
    if (spacing < 1.5) return;
    cv::Mat layer(image.size(), CV_8UC1, cv::Scalar(0));
    const double r = std::hypot(image.cols, image.rows);
    const Vec2 c(image.cols / 2.0, image.rows / 2.0);
    for (int set = 0; set < (cross ? 2 : 1); ++set) {
        const double a = angle + set * std::numbers::pi / 2;
        const Vec2 dir(std::cos(a), std::sin(a));
        const Vec2 nrm(-dir.y(), dir.x());
        for (double d = -r; d < r; d += spacing) {
            const Vec2 m = c + nrm * d, p = m - dir * r, q = m + dir * r;
            cv::line(layer, raster::fixed(p), raster::fixed(q), cv::Scalar(255), 1, cv::LINE_AA, raster::kShift);
        }
    }
    layer &= mask;
    draw::blend(image, layer, colour);
}

cv::Mat room_mask(const Room& room, const Transform& T, cv::Size size) {
    cv::Mat m(size, CV_8UC1, cv::Scalar(0));
    raster::fill(m, raster::to_pixels(room.poly, T, true), cv::Scalar(255));
    return m;
}

}  // namespace sam::synth::styles
