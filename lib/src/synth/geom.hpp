// Internal planar geometry helpers of the synth stage.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "sam/synth/world.hpp"

namespace sam::synth::geom {

inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
inline Vec2 perp(const Vec2& v) { return {-v.y(), v.x()}; }  // CCW normal
inline Vec2 rotate(const Vec2& v, double a) {
    const double c = std::cos(a), s = std::sin(a);
    return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}
// Signed CCW angle from u to v in (-pi, pi].
inline double signed_angle(const Vec2& u, const Vec2& v) { return std::atan2(cross(u, v), u.dot(v)); }

inline double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
    const Vec2 ab = b - a;
    const double l2 = ab.squaredNorm();
    double t = l2 > 0 ? (p - a).dot(ab) / l2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    return (a + t * ab - p).norm();
}

inline bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
    const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
    const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
    return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 && d4 != 0;
}

inline double segment_distance(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
    if (segments_intersect(a, b, c, d)) return 0.0;
    return std::min({point_segment_distance(a, c, d), point_segment_distance(b, c, d),
                     point_segment_distance(c, a, b), point_segment_distance(d, a, b)});
}

inline bool point_in_polygon(const Vec2& p, const std::vector<Vec2>& poly) {
    bool in = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
        const Vec2& a = poly[i];
        const Vec2& b = poly[j];
        if ((a.y() > p.y()) != (b.y() > p.y()) &&
            p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
            in = !in;
    }
    return in;
}

// Distance between a polygon (closed) and a polyline (open); 0 when they touch or the
// polyline lies inside.
inline double polygon_polyline_distance(const std::vector<Vec2>& poly, const std::vector<Vec2>& line) {
    if (!line.empty() && point_in_polygon(line.front(), poly)) return 0.0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec2& a = poly[i];
        const Vec2& b = poly[(i + 1) % poly.size()];
        for (std::size_t k = 0; k + 1 < line.size(); ++k) best = std::min(best, segment_distance(a, b, line[k], line[k + 1]));
    }
    return best;
}

inline double polygon_distance(const std::vector<Vec2>& p, const std::vector<Vec2>& q) {
    if (point_in_polygon(p.front(), q) || point_in_polygon(q.front(), p)) return 0.0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < p.size(); ++i)
        for (std::size_t k = 0; k < q.size(); ++k)
            best = std::min(best, segment_distance(p[i], p[(i + 1) % p.size()], q[k], q[(k + 1) % q.size()]));
    return best;
}

inline double signed_area(const std::vector<Vec2>& poly) {
    double a = 0;
    for (std::size_t i = 0; i < poly.size(); ++i) a += cross(poly[i], poly[(i + 1) % poly.size()]);
    return a / 2;
}

inline void make_ccw(std::vector<Vec2>& poly) {
    if (signed_area(poly) < 0) std::reverse(poly.begin(), poly.end());
}

// Oriented rectangle: centre, unit axis u, half sizes along u and its normal.
inline std::vector<Vec2> oriented_rect(const Vec2& c, const Vec2& u, double hu, double hv) {
    const Vec2 v = perp(u);
    return {c - hu * u - hv * v, c + hu * u - hv * v, c + hu * u + hv * v, c - hu * u + hv * v};
}

struct Box {
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    void add(const Vec2& p) {
        x0 = std::min(x0, p.x()); y0 = std::min(y0, p.y());
        x1 = std::max(x1, p.x()); y1 = std::max(y1, p.y());
    }
    void add(const std::vector<Vec2>& ps) { for (const auto& p : ps) add(p); }
    bool overlaps(const Box& o, double margin) const {
        return x0 - margin <= o.x1 && o.x0 - margin <= x1 && y0 - margin <= o.y1 && o.y0 - margin <= y1;
    }
};

}  // namespace sam::synth::geom
