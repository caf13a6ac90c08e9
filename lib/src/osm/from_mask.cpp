// Road mask -> skeleton -> road network -> SAM (docs/osm.md, "From a road mask").
#include "sam/osm/from_mask.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "sam/error.hpp"
#include "sam/graph/union_find.hpp"

namespace sam::osm {
namespace {

// The 8 neighbours, clockwise from north (the order Zhang-Suen's P2..P9 use).
constexpr int kDx[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr int kDy[8] = {-1, -1, 0, 1, 1, 1, 0, -1};

cv::Mat to_binary(const cv::Mat& mask, int threshold) {
    if (mask.empty()) throw std::invalid_argument("sam_from_mask: empty mask");
    cv::Mat grey;
    if (mask.channels() == 3)
        cv::cvtColor(mask, grey, cv::COLOR_BGR2GRAY);
    else if (mask.channels() == 4)
        cv::cvtColor(mask, grey, cv::COLOR_BGRA2GRAY);
    else
        grey = mask;
    if (grey.depth() == CV_16U) grey.convertTo(grey, CV_8U, 1.0 / 257.0);
    else if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U);
    cv::Mat bin;
    cv::threshold(grey, bin, threshold, 255, cv::THRESH_BINARY);
    return bin;
}

cv::Mat disc(int r) {
    return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
}

// Zhang-Suen leaves diagonal lines as 4-connected staircases, whose pixels have 3
// neighbours and so read as a long run of junction pixels. Removes (in one raster pass,
// sequentially) every skeleton pixel whose neighbours stay 8-connected to each other
// without it and that has a background 4-neighbour: the skeleton becomes 8-thin with the
// same topology and ends.
void thin_staircases(cv::Mat& skel) {
    const int w = skel.cols, h = skel.rows;
    auto on = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && skel.at<uchar>(y, x) != 0; };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (!on(x, y)) continue;
            bool v[8];
            int b = 0;
            for (int k = 0; k < 8; ++k) b += v[k] = on(x + kDx[k], y + kDy[k]);
            if (b < 2 || (v[0] && v[2] && v[4] && v[6])) continue;
            // Flood the neighbour ring: ring positions k, k+1 touch; so do edge positions
            // (even k) two apart (N and E are diagonal neighbours).
            int seen = 0, first = -1;
            for (int k = 0; k < 8; ++k)
                if (v[k]) { first = k; break; }
            int stack[8], top = 0, mark = 1 << first;
            stack[top++] = first;
            while (top) {
                const int k = stack[--top];
                ++seen;
                const int nb[4] = {(k + 1) % 8, (k + 7) % 8, k % 2 == 0 ? (k + 2) % 8 : -1, k % 2 == 0 ? (k + 6) % 8 : -1};
                for (int j : nb)
                    if (j >= 0 && v[j] && !(mark & (1 << j))) mark |= 1 << j, stack[top++] = j;
            }
            if (seen == b) skel.at<uchar>(y, x) = 0;
        }
}

// Skeleton and distance transform of a binary image, computed on a copy padded by
// replicating the border so that roads leaving the image run straight to its edge (and the
// border is no obstacle for the distance transform); both cropped back to the image.
void skeleton_and_distance(const cv::Mat& bin, int pad, cv::Mat& skel, cv::Mat& dist) {
    cv::Mat padded;
    cv::copyMakeBorder(bin, padded, pad, pad, pad, pad, cv::BORDER_REPLICATE);
    cv::Mat s = thin_zhang_suen(padded);
    thin_staircases(s);
    cv::Mat d;
    cv::distanceTransform(padded, d, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    const cv::Rect roi(pad, pad, bin.cols, bin.rows);
    skel = s(roi).clone();
    dist = d(roi).clone();
}

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    const auto mid = v.begin() + static_cast<long>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

// Road width from the distance transform at the centre line: the centre pixel of a road W
// pixels wide lies about W/2 + 0.5 from the nearest background pixel.
double width_from_distance(double d) {
    return std::max(1.0, 2.0 * d - 1.0);
}

double dist_at(const cv::Mat& dist, double x, double y) {
    const int c = std::clamp(static_cast<int>(std::lround(x)), 0, dist.cols - 1);
    const int r = std::clamp(static_cast<int>(std::lround(y)), 0, dist.rows - 1);
    return dist.at<float>(r, c);
}

// Width of a road: median over the middle half of its line (the ends reach into junctions,
// where the distance transform is larger).
double road_width(const std::vector<GeoPoint>& line, const cv::Mat& dist) {
    std::vector<double> d;
    const std::size_t n = line.size();
    const std::size_t lo = n >= 4 ? n / 4 : 0, hi = n >= 4 ? n - n / 4 : n;
    for (std::size_t i = lo; i < hi; ++i) d.push_back(dist_at(dist, line[i].px, line[i].py));
    return width_from_distance(median(d));
}

// The free space's distance transform, each pixel replaced by the maximum within the mask's
// road width: a centre line read from a mask may run a little off the corridor's middle.
cv::Mat free_space_width_field(const cv::Mat& free_space, double mask_width) {
    cv::Mat bin = free_space > 0, dt, out;
    cv::distanceTransform(bin, dt, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    const int r = std::max(1, static_cast<int>(std::lround(0.5 * mask_width)));
    cv::dilate(dt, out, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1)));
    return out;
}

// A road's free-space width: 2 x the median of the field over its whole line.
double free_space_width(const std::vector<GeoPoint>& line, const cv::Mat& field) {
    std::vector<double> d;
    d.reserve(line.size());
    for (const auto& p : line) d.push_back(dist_at(field, p.px, p.py));
    return std::max(1.0, 2.0 * median(d));
}

double arc_length(const std::vector<cv::Point>& path) {
    double s = 0;
    for (std::size_t i = 1; i < path.size(); ++i) s += std::hypot(path[i].x - path[i - 1].x, path[i].y - path[i - 1].y);
    return s;
}

GeoPoint pixel_point(double x, double y) {
    return {x, y, x, y};
}

struct Branch {
    int a = -1, b = -1;           // skeleton node pixels (ids)
    std::vector<cv::Point> path;  // a ... b, 8-connected
    double length = 0.0;
    bool alive = true;
};

// Node pixels (neighbour count != 2) and the pixel chains between them.
void trace_skeleton(const cv::Mat& skel, std::vector<cv::Point>& nodes, std::vector<int>& degree,
                    std::vector<Branch>& branches) {
    const int w = skel.cols, h = skel.rows;
    auto on = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && skel.at<uchar>(y, x) != 0; };
    std::vector<int> id(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), -1);
    auto at = [&](int x, int y) -> int& { return id[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)]; };
    auto count = [&](int x, int y) {
        int n = 0;
        for (int k = 0; k < 8; ++k) n += on(x + kDx[k], y + kDy[k]);
        return n;
    };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (!on(x, y)) continue;
            const int n = count(x, y);
            if (n == 2) continue;
            at(x, y) = static_cast<int>(nodes.size());
            nodes.emplace_back(x, y);
            degree.push_back(n);
        }
    std::vector<char> visited(id.size(), 0);
    for (std::size_t a = 0; a < nodes.size(); ++a) {
        const cv::Point pa = nodes[a];
        for (int k = 0; k < 8; ++k) {
            const int qx = pa.x + kDx[k], qy = pa.y + kDy[k];
            if (!on(qx, qy)) continue;
            const int qn = at(qx, qy);
            if (qn >= 0) {
                if (qn > static_cast<int>(a)) branches.push_back({static_cast<int>(a), qn, {pa, {qx, qy}}});
                continue;
            }
            auto& vq = visited[static_cast<std::size_t>(qy) * static_cast<std::size_t>(w) + static_cast<std::size_t>(qx)];
            if (vq) continue;
            vq = 1;
            Branch br;
            br.a = static_cast<int>(a);
            br.path = {pa, {qx, qy}};
            cv::Point prev = pa, cur{qx, qy};
            while (true) {
                cv::Point next{-1, -1};
                for (int j = 0; j < 8; ++j) {
                    const cv::Point c{cur.x + kDx[j], cur.y + kDy[j]};
                    if (c == prev || !on(c.x, c.y)) continue;
                    next = c;
                    break;
                }
                if (next.x < 0) break;  // cannot happen for a chain pixel (2 neighbours)
                br.path.push_back(next);
                const int nn = at(next.x, next.y);
                if (nn >= 0) {
                    br.b = nn;
                    break;
                }
                auto& vn = visited[static_cast<std::size_t>(next.y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(next.x)];
                if (vn) break;
                vn = 1;
                prev = cur;
                cur = next;
            }
            if (br.b >= 0) branches.push_back(std::move(br));
        }
    }
    for (auto& br : branches) br.length = arc_length(br.path);
}

// Cuts `len` pixels of arc length off the end of line, returning the new end point.
GeoPoint trim_end(std::vector<GeoPoint>& line, double len) {
    double left = len;
    while (line.size() > 2) {
        const GeoPoint& a = line[line.size() - 2];
        const GeoPoint& b = line.back();
        const double d = std::hypot(b.px - a.px, b.py - a.py);
        if (d > left) {
            const double t = (d - left) / d;
            line.back() = pixel_point(a.px + t * (b.px - a.px), a.py + t * (b.py - a.py));
            return line.back();
        }
        left -= d;
        line.pop_back();
    }
    // Two points left: keep at least 1 px of road.
    const GeoPoint& a = line.front();
    GeoPoint& b = line.back();
    const double d = std::hypot(b.px - a.px, b.py - a.py);
    if (d > 1.0) {
        const double t = std::max(1.0, d - left) / d;
        b = pixel_point(a.px + t * (b.px - a.px), a.py + t * (b.py - a.py));
    }
    return b;
}

// The line of a junction arm: a straight-line fit (principal axis) to the branch pixels
// between arc length s0 and s1 from the junction end, pointing away from the junction.
struct ArmLine {
    cv::Point2d p, d;  // a point on the line, unit direction outward
    double width = 0;  // road width over the window
    bool ok = false;
};

ArmLine arm_line(const std::vector<cv::Point>& path, bool from_front, double s0, double s1, const cv::Mat& dist) {
    ArmLine a;
    const std::size_t n = path.size();
    if (n < 2) return a;
    auto pt = [&](std::size_t i) { return from_front ? path[i] : path[n - 1 - i]; };
    std::vector<cv::Point2d> win;
    std::vector<double> dd;
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (i > 0) s += std::hypot(pt(i).x - pt(i - 1).x, pt(i).y - pt(i - 1).y);
        if (s < s0) continue;
        if (s > s1) break;
        win.emplace_back(pt(i).x, pt(i).y);
        dd.push_back(dist_at(dist, pt(i).x, pt(i).y));
    }
    if (win.size() < 3) return a;
    cv::Point2d m(0, 0);
    for (const auto& q : win) m += q;
    m *= 1.0 / static_cast<double>(win.size());
    double sxx = 0, sxy = 0, syy = 0;
    for (const auto& q : win) {
        const cv::Point2d r = q - m;
        sxx += r.x * r.x;
        sxy += r.x * r.y;
        syy += r.y * r.y;
    }
    const double th = 0.5 * std::atan2(2 * sxy, sxx - syy);
    cv::Point2d d(std::cos(th), std::sin(th));
    if (d.dot(win.back() - win.front()) < 0) d = -d;
    a.p = m;
    a.d = d;
    a.width = width_from_distance(median(dd));
    a.ok = true;
    return a;
}

// Least-squares intersection of lines (minimises the summed squared perpendicular
// distances); false when they are (nearly) parallel.
bool intersect_lines(const std::vector<ArmLine>& lines, cv::Point2d& x, double& max_residual) {
    double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
    for (const auto& l : lines) {
        const double m11 = 1 - l.d.x * l.d.x, m12 = -l.d.x * l.d.y, m22 = 1 - l.d.y * l.d.y;
        a11 += m11;
        a12 += m12;
        a22 += m22;
        b1 += m11 * l.p.x + m12 * l.p.y;
        b2 += m12 * l.p.x + m22 * l.p.y;
    }
    const double det = a11 * a22 - a12 * a12;
    if (det < 0.05 * static_cast<double>(lines.size() * lines.size())) return false;
    x = {(a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det};
    max_residual = 0;
    for (const auto& l : lines) {
        const cv::Point2d r = x - l.p;
        max_residual = std::max(max_residual, std::abs(r.x * l.d.y - r.y * l.d.x));
    }
    return true;
}

// Nearest point of a polyline to p: its distance and the index of the segment it lies on.
double nearest_on_line(const std::vector<GeoPoint>& line, const cv::Point2d& p, std::size_t& seg) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
        const cv::Point2d a(line[i].px, line[i].py), b(line[i + 1].px, line[i + 1].py), ab = b - a;
        const double l2 = ab.dot(ab);
        const double u = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
        const cv::Point2d q = a + u * ab;
        const double d = std::hypot(p.x - q.x, p.y - q.y);
        if (d < best) best = d, seg = i;
    }
    return best;
}

// The road point nearest to p: its distance (infinity without roads), road and segment.
double nearest_road(const RoadNetwork& net, const cv::Point2d& p, std::size_t& road, std::size_t& seg) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t r = 0; r < net.roads.size(); ++r) {
        std::size_t s = 0;
        const double dist = nearest_on_line(net.roads[r].line, p, s);
        if (dist < best) best = dist, road = r, seg = s;
    }
    return best;
}

double line_length(const std::vector<GeoPoint>& line) {
    double s = 0;
    for (std::size_t i = 1; i < line.size(); ++i) s += std::hypot(line[i].px - line[i - 1].px, line[i].py - line[i - 1].py);
    return s;
}

// Removes the roads flagged dead (the nodes left without a road go in simplify_road_network).
void drop_dead(RoadNetwork& net, std::vector<char>& dead) {
    std::vector<Road> roads;
    for (std::size_t r = 0; r < net.roads.size(); ++r)
        if (!dead[r]) roads.push_back(std::move(net.roads[r]));
    net.roads = std::move(roads);
    dead.assign(net.roads.size(), 0);
}

// FromMaskOptions::destinations: snap, cut, prune (see there). Pixel frame (mx = px).
// Splits road r after line segment seg at p, which becomes node k: from -> k, k -> to.
void cut_road(RoadNetwork& net, std::size_t r_index, std::size_t seg, const GeoPoint& p, int k) {
    Road& r = net.roads[r_index];
    Road second = r;
    std::vector<GeoPoint> first_line(r.line.begin(), r.line.begin() + static_cast<std::ptrdiff_t>(seg) + 1);
    first_line.push_back(p);
    second.line.assign(r.line.begin() + static_cast<std::ptrdiff_t>(seg) + 1, r.line.end());
    second.line.insert(second.line.begin(), p);
    r.line = std::move(first_line);
    r.to = k;
    second.from = k;
    net.roads.push_back(std::move(second));
}

// The road point a walk through the free space from d reaches first (breadth-first over
// 8-connected free pixels, at most limit steps): road index and segment, or false. Walls stop
// the walk, so a room's destination reaches its corridor through the door. Road within
// keep_off of a destination node is passed over (the walk goes on through it): a spur cut in
// there would leave that destination on a road of no length.
bool reach_road_through_free_space(const RoadNetwork& net, const cv::Mat& free, const cv::Point2d& d, double limit,
                                   double keep_off, std::size_t& road, std::size_t& seg, cv::Point& hit) {
    // The walk moves at most one pixel a step, so it stays in the square of side 2 x limit
    // around its start: the roads are drawn and the walk kept there only (window coordinates).
    const cv::Point start(std::clamp(static_cast<int>(std::lround(d.x)), 0, free.cols - 1),
                          std::clamp(static_cast<int>(std::lround(d.y)), 0, free.rows - 1));
    const int reach = static_cast<int>(std::ceil(limit)) + 1;
    const cv::Rect window = cv::Rect(start.x - reach, start.y - reach, 2 * reach + 1, 2 * reach + 1) & cv::Rect(0, 0, free.cols, free.rows);
    const cv::Mat area = free(window);
    cv::Mat label(window.size(), CV_32S, cv::Scalar(-1));
    std::vector<std::pair<std::size_t, std::size_t>> ids;
    auto local = [&](const GeoPoint& p) {
        return cv::Point(static_cast<int>(std::lround(p.px)) - window.x, static_cast<int>(std::lround(p.py)) - window.y);
    };
    for (std::size_t r = 0; r < net.roads.size(); ++r)
        for (std::size_t i = 0; i + 1 < net.roads[r].line.size(); ++i) {
            if (net.roads[r].highway == "destination") continue;  // another destination's spur
            cv::line(label, local(net.roads[r].line[i]), local(net.roads[r].line[i + 1]), cv::Scalar(static_cast<int>(ids.size())), 3);
            ids.emplace_back(r, i);
        }
    const cv::Mat on_road = label >= 0;
    for (const auto& n : net.nodes)
        if (n.kind == RoadNodeKind::destination)
            cv::circle(label, local(n.pos), static_cast<int>(std::ceil(keep_off)), cv::Scalar(-1), cv::FILLED);
    cv::Mat seen(window.size(), CV_8U, cv::Scalar(0));
    std::vector<cv::Point> frontier{start - window.tl()}, next;
    seen.at<uchar>(frontier.front()) = 1;
    for (int step = 0; !frontier.empty() && step <= limit; ++step) {
        for (const cv::Point& q : frontier) {
            const int id = label.at<int>(q);
            if (id >= 0) {
                road = ids[static_cast<std::size_t>(id)].first;
                seg = ids[static_cast<std::size_t>(id)].second;
                hit = q + window.tl();
                return true;
            }
        }
        next.clear();
        for (const cv::Point& q : frontier)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const cv::Point n(q.x + dx, q.y + dy);
                    if (n.x < 0 || n.y < 0 || n.x >= area.cols || n.y >= area.rows || seen.at<uchar>(n)) continue;
                    if (!area.at<uchar>(n) && !on_road.at<uchar>(n)) continue;
                    seen.at<uchar>(n) = 1;
                    next.push_back(n);
                }
        std::swap(frontier, next);
    }
    return false;
}

void restrict_to_destinations(RoadNetwork& net, const std::vector<cv::Point2d>& dests, double snap, const cv::Mat& free,
                              double spur_limit, double keep_off, FromMaskStats& st) {
    auto degrees = [&] {
        std::vector<int> deg(net.nodes.size(), 0);
        for (const auto& r : net.roads) ++deg[static_cast<std::size_t>(r.from)], ++deg[static_cast<std::size_t>(r.to)];
        return deg;
    };
    auto is_end = [](RoadNodeKind k) { return k == RoadNodeKind::dead_end || k == RoadNodeKind::boundary; };
    // A spur from the road point that a walk through the free space from d reaches first (a
    // room's door onto its corridor): a junction cut into the road there, and a road on to the
    // destination node dest (a new one when < 0). The destination node, or -1 when the walk
    // reaches no road.
    auto join_by_spur = [&](const cv::Point2d& d, int dest) {
        std::size_t road = 0, seg = 0;
        cv::Point hit;
        if (free.empty() || spur_limit <= 0 || !reach_road_through_free_space(net, free, d, spur_limit, keep_off, road, seg, hit))
            return -1;
        const auto& line = net.roads[road].line;
        const cv::Point2d a(line[seg].px, line[seg].py), b(line[seg + 1].px, line[seg + 1].py), ab = b - a;
        const double l2 = ab.dot(ab);
        const double u = l2 > 0 ? std::clamp((cv::Point2d(hit) - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
        const cv::Point2d q = a + u * ab;
        // Placing a destination again (dest >= 0): a road point within keep_off of the road's
        // end node is that node (a junction the spur joins as one more arm), not a second
        // junction beside it. (The first placement keeps cutting there: measured on the real
        // plans, joining the first spurs at the node took office_b from (C) F1 0.75 to 0.40.)
        int j = -1;
        for (const int k : {net.roads[road].from, net.roads[road].to}) {
            if (dest < 0) break;
            const auto& n = net.nodes[static_cast<std::size_t>(k)];
            if (n.kind != RoadNodeKind::destination && std::hypot(n.pos.px - q.x, n.pos.py - q.y) <= keep_off &&
                (j < 0 || std::hypot(n.pos.px - q.x, n.pos.py - q.y) <
                              std::hypot(net.nodes[static_cast<std::size_t>(j)].pos.px - q.x, net.nodes[static_cast<std::size_t>(j)].pos.py - q.y)))
                j = k;
        }
        if (j < 0) {
            j = static_cast<int>(net.nodes.size());
            RoadNode jn;
            jn.kind = RoadNodeKind::junction;
            jn.pos = pixel_point(q.x, q.y);
            net.nodes.push_back(jn);
            cut_road(net, road, seg, jn.pos, j);
        }
        if (dest < 0) {
            RoadNode dn;
            dn.kind = RoadNodeKind::destination;
            dn.pos = pixel_point(d.x, d.y);
            dest = static_cast<int>(net.nodes.size());
            net.nodes.push_back(dn);
        }
        Road spur = net.roads[road];
        spur.from = j;
        spur.to = dest;
        spur.line = {net.nodes[static_cast<std::size_t>(j)].pos, net.nodes[static_cast<std::size_t>(dest)].pos};
        spur.highway = "destination";
        net.roads.push_back(std::move(spur));
        return dest;
    };
    // How each destination was placed, and its node (-1: left out).
    enum class Placed { end, road, spur, none };
    std::vector<std::pair<Placed, int>> placed;
    // 1. Snap each destination, in the order given.
    for (const auto& d : dests) {
        const auto deg = degrees();
        int end = -1;
        double de = std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k < net.nodes.size(); ++k) {
            const auto& n = net.nodes[k];
            if (!is_end(n.kind) || deg[k] != 1) continue;
            const double dist = std::hypot(n.pos.px - d.x, n.pos.py - d.y);
            if (dist < de) de = dist, end = static_cast<int>(k);
        }
        std::size_t road = 0, seg = 0;
        const double dr = nearest_road(net, d, road, seg);
        const GeoPoint at = pixel_point(d.x, d.y);
        // A free end close by wins over a road point a little closer: roads end short of where
        // an annotator put the destination, or run on past it.
        if (end >= 0 && de <= snap && de <= dr + 0.5 * snap) {
            auto& n = net.nodes[static_cast<std::size_t>(end)];
            n.kind = RoadNodeKind::destination;
            n.pos = at;
            for (auto& r : net.roads) {
                if (r.from == end) r.line.front() = at;
                if (r.to == end) r.line.back() = at;
            }
            ++st.destinations_at_ends;
            placed.emplace_back(Placed::end, end);
        } else if (dr <= snap) {
            // Cut the road at its nearest point: from -> destination, destination -> to.
            const int k = static_cast<int>(net.nodes.size());
            RoadNode n;
            n.kind = RoadNodeKind::destination;
            n.pos = at;
            net.nodes.push_back(n);
            cut_road(net, road, seg, at, k);
            ++st.destinations_on_roads;
            placed.emplace_back(Placed::road, k);
        } else if (const int k = join_by_spur(d, -1); k >= 0) {
            ++st.destinations_by_spur;
            placed.emplace_back(Placed::spur, k);
        } else {
            ++st.destinations_unsnapped;
            placed.emplace_back(Placed::none, -1);
        }
    }
    if (st.destinations_at_ends + st.destinations_on_roads + st.destinations_by_spur == 0) return;  // nothing to span: keep it all

    std::vector<char> dead(net.roads.size(), 0);
    auto prune = [&] {
        for (;;) {
            dead.assign(net.roads.size(), 0);  // spurs and cuts add roads
            const auto deg = degrees();
            bool changed = false;
            for (std::size_t r = 0; r < net.roads.size(); ++r)
                for (int k : {net.roads[r].from, net.roads[r].to})
                    if (!dead[r] && deg[static_cast<std::size_t>(k)] == 1 &&
                        net.nodes[static_cast<std::size_t>(k)].kind != RoadNodeKind::destination)
                        dead[r] = 1, changed = true, ++st.pruned_roads;
            drop_dead(net, dead);
            if (!changed) return;
        }
    };
    prune();
    // 2. A destination cut into a road whose both sides lead on: the SAM's destinations are
    // road ends (out-degree 1), so the shorter side is cut off there and pruned back.
    auto cut_shorter_sides = [&] {
        for (;;) {
            dead.assign(net.roads.size(), 0);
            const auto deg = degrees();
            std::size_t cut = net.roads.size();
            double shortest = std::numeric_limits<double>::infinity();
            for (std::size_t k = 0; k < net.nodes.size() && cut == net.roads.size(); ++k) {
                if (net.nodes[k].kind != RoadNodeKind::destination || deg[k] < 2) continue;
                for (std::size_t r = 0; r < net.roads.size(); ++r)
                    if ((net.roads[r].from == static_cast<int>(k) || net.roads[r].to == static_cast<int>(k)) &&
                        line_length(net.roads[r].line) < shortest)
                        shortest = line_length(net.roads[r].line), cut = r;
            }
            if (cut == net.roads.size()) break;
            dead[cut] = 1;
            ++st.pruned_roads;
            drop_dead(net, dead);
            prune();
        }
    };
    // 2b. A destination alone in its piece of the network (a skeleton fragment, or the branch
    // the walk from its room met before the corridor) has been pruned back to a bare node. It
    // is placed once more on what is left: cut into the nearest road within the snap distance
    // (then step 2 again), else joined by a spur through the free space; else it is left out
    // and counted (destinations_isolated). Each is placed again at most once.
    std::vector<char> again(placed.size(), 0);
    for (bool changed = true; changed;) {
        cut_shorter_sides();
        changed = false;
        for (std::size_t i = 0; i < placed.size(); ++i) {
            const int k = placed[i].second;
            if (k < 0 || again[i] || degrees()[static_cast<std::size_t>(k)] > 0) continue;
            again[i] = 1;
            const cv::Point2d d(net.nodes[static_cast<std::size_t>(k)].pos.px, net.nodes[static_cast<std::size_t>(k)].pos.py);
            std::size_t road = 0, seg = 0;
            const double dr = nearest_road(net, d, road, seg);
            if (dr <= snap) {
                cut_road(net, road, seg, net.nodes[static_cast<std::size_t>(k)].pos, k);
                placed[i].first = Placed::road;
                changed = true;
            } else if (join_by_spur(d, k) >= 0) {
                placed[i].first = Placed::spur;
            }
        }
    }
    // The counts tell where each destination ended up.
    st.destinations_at_ends = st.destinations_on_roads = st.destinations_by_spur = 0;
    {
        const auto deg = degrees();
        for (const auto& [how, k] : placed) {
            if (k < 0) continue;
            if (deg[static_cast<std::size_t>(k)] == 0) ++st.destinations_isolated;
            else if (how == Placed::end) ++st.destinations_at_ends;
            else if (how == Placed::road) ++st.destinations_on_roads;
            else ++st.destinations_by_spur;
        }
    }
    // 3. Components without a destination go.
    dead.assign(net.roads.size(), 0);
    UnionFind uf(net.nodes.size());
    for (const auto& r : net.roads) uf.unite(r.from, r.to);
    std::vector<char> has(net.nodes.size(), 0);
    for (std::size_t k = 0; k < net.nodes.size(); ++k)
        if (net.nodes[k].kind == RoadNodeKind::destination) has[static_cast<std::size_t>(uf.find(static_cast<int>(k)))] = 1;
    for (std::size_t r = 0; r < net.roads.size(); ++r)
        if (!has[static_cast<std::size_t>(uf.find(net.roads[r].from))]) dead[r] = 1, ++st.pruned_roads;
    drop_dead(net, dead);
}

// FromMaskOptions::bridge_gap_k: the joins across gaps in the cleaned mask `bin` (whose
// skeleton is `skel`), drawn into it. Returns how many were drawn.
std::size_t bridge_gaps(cv::Mat& bin, const cv::Mat& skel, double width, const FromMaskOptions& opt) {
    const double reach = opt.bridge_gap_k * width;
    if (reach <= 0) return 0;
    std::vector<cv::Point> px;
    std::vector<int> pdeg;
    std::vector<Branch> branches;
    trace_skeleton(skel, px, pdeg, branches);
    std::vector<cv::Point> sk;
    if (cv::countNonZero(skel) > 0) cv::findNonZero(skel, sk);
    // The skeleton pixels in square cells of the reach (raster order within each cell), so
    // that an end looks only at the 3 x 3 cells around it.
    const int cell = std::max(1, static_cast<int>(std::ceil(reach)));
    const int gw = (bin.cols + cell - 1) / cell, gh = (bin.rows + cell - 1) / cell;
    std::vector<std::vector<cv::Point>> grid(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh));
    for (const auto& q : sk) grid[static_cast<std::size_t>(q.y / cell) * static_cast<std::size_t>(gw) + static_cast<std::size_t>(q.x / cell)].push_back(q);
    const cv::Mat& through = opt.bridge_through.empty() ? opt.free_space : opt.bridge_through;
    if (!through.empty() && (through.size() != bin.size() || through.type() != CV_8UC1))
        throw std::invalid_argument("sam_from_mask: the bridge mask must be an 8-bit single-channel image of the mask's size");
    const double cos_max = std::cos(opt.bridge_angle_deg * CV_PI / 180.0);
    const int W = bin.cols, H = bin.rows;
    // Skeleton pixels reached from the current end (stamp = end index + 1), by a walk along
    // the skeleton of at most 3 x reach steps.
    std::vector<int> stamp(static_cast<std::size_t>(W) * static_cast<std::size_t>(H), 0);
    auto idx = [&](const cv::Point& p) { return static_cast<std::size_t>(p.y) * static_cast<std::size_t>(W) + static_cast<std::size_t>(p.x); };
    std::vector<std::pair<cv::Point, cv::Point>> joins;
    int end_no = 0;
    for (const auto& br : branches)
        for (int side = 0; side < 2; ++side) {
            const int node = side == 0 ? br.a : br.b;
            if (pdeg[static_cast<std::size_t>(node)] != 1 || br.length < width) continue;
            const cv::Point e = px[static_cast<std::size_t>(node)];
            if (e.x < width || e.y < width || e.x > W - 1 - width || e.y > H - 1 - width) continue;  // an exit
            // Heading: from the branch point about two road widths in, out to the end.
            cv::Point back = e;
            double s = 0;
            for (std::size_t i = 1; i < br.path.size(); ++i) {
                const cv::Point& p = br.path[side == 0 ? i : br.path.size() - 1 - i];
                const cv::Point& q = br.path[side == 0 ? i - 1 : br.path.size() - i];
                s += std::hypot(p.x - q.x, p.y - q.y);
                back = p;
                if (s >= 2.0 * width) break;
            }
            cv::Point2d d(e.x - back.x, e.y - back.y);
            const double dl = std::hypot(d.x, d.y);
            if (dl < 1.0) continue;
            d *= 1.0 / dl;
            ++end_no;
            std::vector<cv::Point> frontier{e}, next;
            stamp[idx(e)] = end_no;
            const int steps = static_cast<int>(std::ceil(3.0 * reach));
            for (int k = 0; k < steps && !frontier.empty(); ++k) {
                next.clear();
                for (const auto& p : frontier)
                    for (int j = 0; j < 8; ++j) {
                        const cv::Point c(p.x + kDx[j], p.y + kDy[j]);
                        if (c.x < 0 || c.y < 0 || c.x >= W || c.y >= H || !skel.at<uchar>(c.y, c.x) || stamp[idx(c)] == end_no) continue;
                        stamp[idx(c)] = end_no;
                        next.push_back(c);
                    }
                frontier.swap(next);
            }
            // The nearest such pixel; of equally near ones the first in raster order.
            double best = reach;
            cv::Point hit(-1, -1);
            const int cx = e.x / cell, cy = e.y / cell;
            for (int gy = std::max(0, cy - 1); gy <= std::min(gh - 1, cy + 1); ++gy)
                for (int gx = std::max(0, cx - 1); gx <= std::min(gw - 1, cx + 1); ++gx)
                    for (const auto& q : grid[static_cast<std::size_t>(gy) * static_cast<std::size_t>(gw) + static_cast<std::size_t>(gx)]) {
                        const double vx = q.x - e.x, vy = q.y - e.y, r = std::hypot(vx, vy);
                        if (r >= reach || r < 1.0 || r > best || (vx * d.x + vy * d.y) < cos_max * r || stamp[idx(q)] == end_no)
                            continue;
                        if (r == best && hit.x >= 0 && (q.y > hit.y || (q.y == hit.y && q.x > hit.x))) continue;
                        best = r;
                        hit = q;
                    }
            if (hit.x < 0) continue;
            if (!through.empty()) {
                int off = 0, blocked = 0;
                for (cv::LineIterator it(bin, e, hit, 8); it.pos() != hit; ++it) {
                    const cv::Point p = it.pos();
                    if (bin.at<uchar>(p.y, p.x)) continue;
                    ++off;
                    if (!through.at<uchar>(p.y, p.x)) ++blocked;
                }
                if (10 * blocked > off) continue;
            }
            joins.emplace_back(e, hit);
        }
    const int thick = std::max(1, static_cast<int>(std::lround(width)));
    for (const auto& [a, b] : joins) cv::line(bin, a, b, cv::Scalar(255), thick, cv::LINE_8);
    return joins.size();
}

}  // namespace

bool FromMaskOptions::is_valid(std::string* error) const {
    auto fail = [&](const std::string& m) {
        if (error) *error = m;
        return false;
    };
    if (threshold < 0 || threshold > 254) return fail("threshold must be 0..254");
    if (open_px < 0 || close_px < 0 || open_px > 50 || close_px > 50) return fail("open/close radius must be 0..50 px");
    if (!(road_width_px >= 0) || road_width_px > 1000) return fail("road width must be 0 (auto) or a positive number of px");
    if (!(node_k > 0) || node_k > 10) return fail("node_k must be in (0, 10]");
    if (!(arm_fraction > 0) || arm_fraction > 0.5) return fail("arm fraction must be in (0, 0.5]");
    if (!(corner_angle_deg >= 0) || corner_angle_deg > 180) return fail("corner angle must be 0..180 degrees");
    if (!(turn_threshold_deg > 0) || turn_threshold_deg >= 90) return fail("turn threshold must be in (0, 90) degrees");
    if (!(max_deviation_px >= 0) || !(border_px >= 0)) return fail("max deviation and border must be >= 0");
    if (!std::isfinite(min_area_px) || !std::isfinite(min_hole_px) || !std::isfinite(min_branch_px) ||
        !std::isfinite(merge_px))
        return fail("thresholds must be finite");
    if (!(merge_collinear_k >= 0) || merge_collinear_k > 10 || !(merge_residual_k > 0) || merge_residual_k > 10 ||
        !(merge_arm_from_k >= 0) || !(merge_arm_to_k > merge_arm_from_k) || merge_arm_to_k > 100)
        return fail("crossroad merge factors out of range");
    if (!std::isfinite(destination_snap_px)) return fail("destination snap distance must be finite");
    if (!std::isfinite(destination_spur_px)) return fail("destination spur length must be finite");
    if (!(bridge_gap_k >= 0) || bridge_gap_k > 100 || !(bridge_angle_deg > 0) || bridge_angle_deg >= 90)
        return fail("gap bridging: k must be 0..100 and the angle in (0, 90) degrees");
    for (const auto& d : destinations)
        if (!std::isfinite(d.x) || !std::isfinite(d.y)) return fail("destination positions must be finite");
    return true;
}

cv::Mat thin_zhang_suen(const cv::Mat& binary) {
    CV_Assert(binary.type() == CV_8UC1);
    cv::Mat img;
    cv::copyMakeBorder(binary, img, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
    img = img > 0;
    img /= 255;  // 0 / 1
    std::vector<cv::Point> fg;
    for (int y = 1; y < img.rows - 1; ++y)
        for (int x = 1; x < img.cols - 1; ++x)
            if (img.at<uchar>(y, x)) fg.emplace_back(x, y);
    std::vector<cv::Point> kill;
    bool changed = true;
    while (changed) {
        changed = false;
        for (int step = 0; step < 2; ++step) {
            kill.clear();
            for (const auto& p : fg) {
                int v[8];
                int b = 0;
                for (int k = 0; k < 8; ++k) b += v[k] = img.at<uchar>(p.y + kDy[k], p.x + kDx[k]);
                if (b < 2 || b > 6) continue;
                int a = 0;
                for (int k = 0; k < 8; ++k) a += v[k] == 0 && v[(k + 1) % 8] == 1;
                if (a != 1) continue;
                // v[0] = P2 (N), v[2] = P4 (E), v[4] = P6 (S), v[6] = P8 (W).
                if (step == 0 ? (v[0] * v[2] * v[4] == 0 && v[2] * v[4] * v[6] == 0)
                              : (v[0] * v[2] * v[6] == 0 && v[0] * v[4] * v[6] == 0))
                    kill.push_back(p);
            }
            for (const auto& p : kill) img.at<uchar>(p.y, p.x) = 0;
            if (!kill.empty()) {
                changed = true;
                fg.erase(std::remove_if(fg.begin(), fg.end(), [&](const cv::Point& p) { return !img.at<uchar>(p.y, p.x); }),
                         fg.end());
            }
        }
    }
    cv::Mat out = img(cv::Rect(1, 1, binary.cols, binary.rows)) * 255;
    return out;
}

cv::Mat clean_road_mask(const cv::Mat& mask, const FromMaskOptions& opt, double width_px, FromMaskStats* stats) {
    cv::Mat bin = to_binary(mask, opt.threshold);
    if (opt.open_px > 0) cv::morphologyEx(bin, bin, cv::MORPH_OPEN, disc(opt.open_px));
    if (opt.close_px > 0) cv::morphologyEx(bin, bin, cv::MORPH_CLOSE, disc(opt.close_px), cv::Point(-1, -1), 1,
                                           cv::BORDER_REPLICATE);
    if (width_px <= 0) return bin;
    const double min_area = opt.min_area_px >= 0 ? opt.min_area_px : 3.0 * width_px * width_px;
    const double min_hole = opt.min_hole_px >= 0 ? opt.min_hole_px : 2.0 * width_px * width_px;
    cv::Mat labels, st, cen;
    // Small road components.
    const int n = cv::connectedComponentsWithStats(bin, labels, st, cen, 8, CV_32S);
    std::vector<char> drop(static_cast<std::size_t>(n), 0);
    std::size_t dropped = 0;
    for (int i = 1; i < n; ++i)
        if (st.at<int>(i, cv::CC_STAT_AREA) < min_area) drop[static_cast<std::size_t>(i)] = 1, ++dropped;
    // Holes: background components not touching the border.
    cv::Mat inv = bin == 0;
    cv::Mat hl, hst, hcen;
    const int nh = cv::connectedComponentsWithStats(inv, hl, hst, hcen, 4, CV_32S);
    std::vector<char> fill(static_cast<std::size_t>(nh), 0);
    std::size_t filled = 0;
    for (int i = 1; i < nh; ++i) {
        const int x = hst.at<int>(i, cv::CC_STAT_LEFT), y = hst.at<int>(i, cv::CC_STAT_TOP);
        const int w = hst.at<int>(i, cv::CC_STAT_WIDTH), h = hst.at<int>(i, cv::CC_STAT_HEIGHT);
        const bool border = x == 0 || y == 0 || x + w == bin.cols || y + h == bin.rows;
        if (!border && hst.at<int>(i, cv::CC_STAT_AREA) < min_hole) fill[static_cast<std::size_t>(i)] = 1, ++filled;
    }
    for (int y = 0; y < bin.rows; ++y)
        for (int x = 0; x < bin.cols; ++x) {
            uchar& v = bin.at<uchar>(y, x);
            if (v && drop[static_cast<std::size_t>(labels.at<int>(y, x))]) v = 0;
            else if (!v && fill[static_cast<std::size_t>(hl.at<int>(y, x))]) v = 255;
        }
    if (stats) {
        stats->dropped_components = dropped;
        stats->filled_holes = filled;
    }
    return bin;
}

RoadNetwork road_network_from_mask(const cv::Mat& mask, const FromMaskOptions& opt, FromMaskStats* stats) {
    std::string why;
    if (!opt.is_valid(&why)) throw std::invalid_argument("sam_from_mask: " + why);
    if (!opt.free_space.empty() && (opt.free_space.size() != mask.size() || opt.free_space.type() != CV_8UC1))
        throw std::invalid_argument("sam_from_mask: the free space must be an 8-bit single-channel image of the mask's size");
    FromMaskStats st;
    const int W = mask.cols, H = mask.rows;

    // 1. Road width: given, or estimated on the opened/closed mask.
    double width = opt.road_width_px;
    if (width <= 0) {
        const cv::Mat bin = clean_road_mask(mask, opt, 0.0);
        cv::Mat sk, dt;
        double maxd = 0;
        cv::distanceTransform(bin, dt, cv::DIST_L2, cv::DIST_MASK_PRECISE);
        cv::minMaxLoc(dt, nullptr, &maxd);
        skeleton_and_distance(bin, static_cast<int>(std::ceil(maxd)) + 2, sk, dt);
        std::vector<double> d;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                if (sk.at<uchar>(y, x)) d.push_back(dt.at<float>(y, x));
        if (d.empty()) throw Error("no road in the mask (nothing above the threshold after cleaning)");
        width = width_from_distance(median(d));
    }
    st.road_width_px = width;

    // 2. Clean, skeletonise.
    cv::Mat bin = clean_road_mask(mask, opt, width, &st);
    cv::Mat skel, dist;
    skeleton_and_distance(bin, static_cast<int>(std::ceil(width)) + 2, skel, dist);
    st.bridged_gaps = bridge_gaps(bin, skel, width, opt);
    if (st.bridged_gaps > 0) skeleton_and_distance(bin, static_cast<int>(std::ceil(width)) + 2, skel, dist);
    st.road_pixels = static_cast<std::size_t>(cv::countNonZero(bin));
    st.skeleton_pixels = static_cast<std::size_t>(cv::countNonZero(skel));
    if (st.skeleton_pixels == 0) throw Error("no road in the mask (nothing above the threshold after cleaning)");

    // 3. Skeleton graph; junction pixels joined by short chains are one junction.
    std::vector<cv::Point> px;
    std::vector<int> pdeg;
    std::vector<Branch> branches;
    trace_skeleton(skel, px, pdeg, branches);
    const double merge = opt.merge_px >= 0 ? opt.merge_px : width;
    const double min_branch = opt.min_branch_px >= 0 ? opt.min_branch_px : width;
    UnionFind uf(px.size());
    for (const auto& br : branches)
        if (pdeg[static_cast<std::size_t>(br.a)] >= 3 && pdeg[static_cast<std::size_t>(br.b)] >= 3 && br.length < merge)
            uf.unite(br.a, br.b);
    auto cl = [&](int p) { return uf.find(p); };
    // Chains inside one junction are the junction itself (short loops, skeleton artefacts).
    for (auto& br : branches)
        if (cl(br.a) == cl(br.b) && (br.length < 3.0 * merge || br.path.size() <= 2)) br.alive = false;

    auto at_border = [&](const cv::Point& p) {
        return p.x < opt.border_px || p.y < opt.border_px || p.x > W - 1 - opt.border_px || p.y > H - 1 - opt.border_px;
    };
    // 4. Prune spurs: short branches from a junction to a free end, repeatedly (the two
    // corner spurs of a square road end go in one pass, leaving the end at their fork).
    std::vector<int> deg(px.size(), 0);
    auto degrees = [&]() {
        std::fill(deg.begin(), deg.end(), 0);
        for (const auto& br : branches)
            if (br.alive) ++deg[static_cast<std::size_t>(cl(br.a))], ++deg[static_cast<std::size_t>(cl(br.b))];
    };
    // A road leaving through an image corner: the padded skeleton forks into a short spur to
    // each of the two borders. Keep the longer one (one exit), before the pruning below can
    // take both and leave a dead end.
    auto one_exit_per_corner = [&]() {
        degrees();
        std::map<int, std::vector<std::size_t>> corner_spurs;
        for (std::size_t i = 0; i < branches.size(); ++i) {
            const auto& br = branches[i];
            if (!br.alive || br.length >= 2.0 * min_branch) continue;
            const int ca = cl(br.a), cb = cl(br.b);
            const int da = deg[static_cast<std::size_t>(ca)], db = deg[static_cast<std::size_t>(cb)];
            if ((da == 1) == (db == 1) || std::max(da, db) < 3) continue;
            if (at_border(da == 1 ? px[static_cast<std::size_t>(br.a)] : px[static_cast<std::size_t>(br.b)]))
                corner_spurs[da == 1 ? cb : ca].push_back(i);
        }
        auto side = [&](const cv::Point& p) {
            return (p.x < opt.border_px || p.x > W - 1 - opt.border_px ? 1 : 0) |
                   (p.y < opt.border_px || p.y > H - 1 - opt.border_px ? 2 : 0);
        };
        auto free_end = [&](const Branch& br) {
            return deg[static_cast<std::size_t>(cl(br.a))] == 1 ? px[static_cast<std::size_t>(br.a)] : px[static_cast<std::size_t>(br.b)];
        };
        for (const auto& [c, sp] : corner_spurs) {
            if (sp.size() != 2) continue;
            auto& b1 = branches[sp[0]];
            auto& b2 = branches[sp[1]];
            const int s1 = side(free_end(b1)), s2 = side(free_end(b2));
            if ((s1 | s2) != 3 || s1 == 3 || s2 == 3) continue;  // not one x-side and one y-side
            (b1.length < b2.length ? b1 : b2).alive = false;
            ++st.pruned_spurs;
        }
        degrees();
    };
    one_exit_per_corner();
    for (int iter = 0; iter < 50; ++iter) {
        degrees();
        std::vector<std::size_t> cut;
        for (std::size_t i = 0; i < branches.size(); ++i) {
            const auto& br = branches[i];
            if (!br.alive) continue;
            const int ca = cl(br.a), cb = cl(br.b);
            const int da = deg[static_cast<std::size_t>(ca)], db = deg[static_cast<std::size_t>(cb)];
            if (da != 1 && db != 1) continue;
            const cv::Point end = da == 1 ? px[static_cast<std::size_t>(br.a)] : px[static_cast<std::size_t>(br.b)];
            const double limit = at_border(end) ? 0.5 * min_branch : min_branch;
            const bool spur = (da == 1) != (db == 1) && std::max(da, db) >= 3;
            const bool fragment = da == 1 && db == 1;
            if ((spur || fragment) && br.length < limit) cut.push_back(i);
        }
        if (cut.empty()) break;
        for (auto i : cut) branches[i].alive = false;
        st.pruned_spurs += cut.size();
    }
    one_exit_per_corner();

    // 4b. Crossroads whose skeleton split into two T's (or Y's) joined by a short chain: the
    // outer arms of the pair all pass through one point, near the chain. They become one
    // junction centred at the least-squares intersection of the arm lines.
    std::map<int, cv::Point2d> centre;
    if (opt.merge_collinear_k > 0) {
        auto arms_of = [&](int c, std::size_t skip_a, std::size_t skip_b, std::vector<ArmLine>& out, double s0k, double s1k) {
            for (std::size_t i = 0; i < branches.size(); ++i) {
                const auto& br = branches[i];
                if (!br.alive || i == skip_a || i == skip_b) continue;
                for (int end = 0; end < 2; ++end) {
                    if (cl(end == 0 ? br.a : br.b) != c) continue;
                    // The arm's pixels out to s1, through pass-through (degree-2) clusters.
                    std::vector<cv::Point> path;
                    std::size_t bi = i;
                    bool front = end == 0;
                    double len = 0;
                    for (int hop = 0; hop < 64; ++hop) {
                        const auto& b = branches[bi];
                        if (front) path.insert(path.end(), b.path.begin(), b.path.end());
                        else path.insert(path.end(), b.path.rbegin(), b.path.rend());
                        len += b.length;
                        const int far = cl(front ? b.b : b.a);
                        if (len >= s1k || far == c || deg[static_cast<std::size_t>(far)] != 2) break;
                        std::size_t next = branches.size();
                        for (std::size_t j = 0; j < branches.size() && next == branches.size(); ++j)
                            if (j != bi && branches[j].alive && (cl(branches[j].a) == far || cl(branches[j].b) == far)) next = j;
                        if (next == branches.size()) break;
                        front = cl(branches[next].a) == far;
                        bi = next;
                    }
                    out.push_back(arm_line(path, true, s0k, s1k, dist));
                }
            }
        };
        std::vector<std::size_t> links;
        for (std::size_t i = 0; i < branches.size(); ++i) {
            const auto& br = branches[i];
            if (!br.alive) continue;
            const int ca = cl(br.a), cb = cl(br.b);
            if (ca == cb || deg[static_cast<std::size_t>(ca)] < 3 || deg[static_cast<std::size_t>(cb)] < 3) continue;
            if (br.length < opt.merge_collinear_k * 2.0 * width) links.push_back(i);
        }
        std::stable_sort(links.begin(), links.end(),
                         [&](std::size_t a, std::size_t b) { return branches[a].length < branches[b].length; });
        std::vector<char> merged(px.size(), 0);
        for (std::size_t li : links) {
            auto& link = branches[li];
            const int ca = cl(link.a), cb = cl(link.b);
            if (merged[static_cast<std::size_t>(ca)] || merged[static_cast<std::size_t>(cb)]) continue;
            std::vector<ArmLine> arms;
            arms_of(ca, li, li, arms, opt.merge_arm_from_k * width, opt.merge_arm_to_k * width);
            arms_of(cb, li, li, arms, opt.merge_arm_from_k * width, opt.merge_arm_to_k * width);
            if (arms.size() < 4 || arms.size() > 6) continue;
            bool ok = true;
            double lw = width;
            for (const auto& a : arms) ok = ok && a.ok, lw = std::max(lw, a.ok ? a.width : 0.0);
            if (!ok || link.length > opt.merge_collinear_k * lw) continue;
            // No two arms leave in (nearly) the same direction.
            for (std::size_t i = 0; i < arms.size() && ok; ++i)
                for (std::size_t j = i + 1; j < arms.size() && ok; ++j) ok = arms[i].d.dot(arms[j].d) < std::cos(30.0 * CV_PI / 180.0);
            cv::Point2d x;
            double res = 0;
            if (!ok || !intersect_lines(arms, x, res) || res > opt.merge_residual_k * lw) continue;
            const cv::Point2d mid(0.5 * (px[static_cast<std::size_t>(link.a)].x + px[static_cast<std::size_t>(link.b)].x),
                                  0.5 * (px[static_cast<std::size_t>(link.a)].y + px[static_cast<std::size_t>(link.b)].y));
            if (std::hypot(x.x - mid.x, x.y - mid.y) > 0.5 * link.length + 0.5 * lw) continue;
            link.alive = false;
            uf.unite(ca, cb);
            const int c = cl(ca);
            merged[static_cast<std::size_t>(c)] = 1;
            centre[c] = x;
            ++st.merged_crossroads;
        }
        degrees();
    }

    // An end is an exit when it lies at the border, or when road runs straight from it to the
    // nearest border within half a road width (a skeleton end that retreated from an image
    // corner, where the padding cannot continue the road).
    auto reaches_border = [&](const cv::Point& p) {
        if (at_border(p)) return true;
        const int d[4] = {p.x, W - 1 - p.x, p.y, H - 1 - p.y};
        const int k = static_cast<int>(std::min_element(d, d + 4) - d);
        if (d[k] > 0.5 * width + opt.border_px) return false;
        for (int t = 0; t <= d[k]; ++t) {
            const int x = k == 0 ? p.x - t : k == 1 ? p.x + t : p.x;
            const int y = k == 2 ? p.y - t : k == 3 ? p.y + t : p.y;
            if (!bin.at<uchar>(y, x)) return false;
        }
        return true;
    };

    // 5. Road network: a node per cluster with roads, a road per branch (centre to centre).
    RoadNetwork net;
    std::vector<int> node_of(px.size(), -1);
    std::vector<double> sx(px.size(), 0), sy(px.size(), 0), sn(px.size(), 0);
    for (std::size_t p = 0; p < px.size(); ++p) {
        const auto c = static_cast<std::size_t>(cl(static_cast<int>(p)));
        sx[c] += px[p].x;
        sy[c] += px[p].y;
        sn[c] += 1;
    }
    for (std::size_t p = 0; p < px.size(); ++p) {
        if (cl(static_cast<int>(p)) != static_cast<int>(p) || deg[p] == 0) continue;
        RoadNode n;
        if (const auto it = centre.find(static_cast<int>(p)); it != centre.end())
            n.pos = pixel_point(it->second.x, it->second.y);
        else
            n.pos = pixel_point(sx[p] / sn[p], sy[p] / sn[p]);
        if (deg[p] >= 2)
            n.kind = RoadNodeKind::junction;
        else
            n.kind = reaches_border(cv::Point(static_cast<int>(std::lround(n.pos.px)), static_cast<int>(std::lround(n.pos.py))))
                         ? RoadNodeKind::boundary
                         : RoadNodeKind::dead_end;
        node_of[p] = static_cast<int>(net.nodes.size());
        net.nodes.push_back(std::move(n));
    }
    for (const auto& br : branches) {
        if (!br.alive) continue;
        Road r;
        r.from = node_of[static_cast<std::size_t>(cl(br.a))];
        r.to = node_of[static_cast<std::size_t>(cl(br.b))];
        r.line.push_back(net.nodes[static_cast<std::size_t>(r.from)].pos);
        for (std::size_t i = 1; i + 1 < br.path.size(); ++i) r.line.push_back(pixel_point(br.path[i].x, br.path[i].y));
        r.line.push_back(net.nodes[static_cast<std::size_t>(r.to)].pos);
        r.highway = "road";
        net.roads.push_back(std::move(r));
    }
    // Exits: the destination half a road width inside the border (as sam-synth places them).
    for (auto& r : net.roads) {
        for (int end = 0; end < 2; ++end) {
            const int k = end == 0 ? r.from : r.to;
            auto& node = net.nodes[static_cast<std::size_t>(k)];
            if (node.kind != RoadNodeKind::boundary) continue;
            if (end == 0) std::reverse(r.line.begin(), r.line.end());
            node.pos = trim_end(r.line, 0.5 * road_width(r.line, dist));
            if (end == 0) std::reverse(r.line.begin(), r.line.end());
        }
    }

    // 5b. The part the user's destinations span.
    const bool had_roads = !net.roads.empty();
    if (!opt.destinations.empty())
        restrict_to_destinations(net, opt.destinations, opt.destination_snap_px >= 0 ? opt.destination_snap_px : 4.0 * width,
                                 opt.free_space, opt.destination_spur_px >= 0 ? opt.destination_spur_px : 25.0 * width, width, st);

    // 6. Splice pass-through nodes, split sharp bends into corners (the OSM pipeline's code).
    NetworkOptions no;
    no.tolerance_m = 0;
    no.bend_angle_deg = opt.corner_angle_deg;
    no.bend_window_m = opt.corner_window_px >= 0 ? opt.corner_window_px : opt.corner_window_k * width;
    no.bend_min_end_m = no.bend_window_m;
    no.max_deviation_m = opt.max_deviation_px;
    simplify_road_network(net, no);
    if (net.roads.empty() && had_roads && !opt.destinations.empty())
        throw Error("no road in the mask that the " + std::to_string(opt.destinations.size()) +
                    " destinations reach (every one too far from a road, or alone on a piece of road)");
    if (net.roads.empty()) throw Error("no road in the mask (only skeleton fragments shorter than --min-branch)");

    // 7. Each cluster's arm offset: node_k x its widest arm (the mask's width), or the upper
    // median of its arms' free-space widths.
    const bool free = !opt.free_space.empty();
    cv::Mat free_dist;
    if (free) free_dist = free_space_width_field(opt.free_space, width);
    std::vector<std::vector<double>> arm_w(net.nodes.size());
    std::vector<double> all_w;
    for (const auto& r : net.roads) {
        const double w = free ? free_space_width(r.line, free_dist) : road_width(r.line, dist);
        all_w.push_back(w);
        for (int k : {r.from, r.to}) arm_w[static_cast<std::size_t>(k)].push_back(w);
    }
    st.arm_width_px = all_w.empty() ? width : median(all_w);
    for (std::size_t k = 0; k < net.nodes.size(); ++k) {
        auto& n = net.nodes[k];
        const auto& ws = arm_w[k];
        const double w = ws.empty() ? st.arm_width_px : free ? median(ws) : *std::max_element(ws.begin(), ws.end());
        if (n.kind == RoadNodeKind::junction || n.kind == RoadNodeKind::bend) n.arm_offset_m = opt.node_k * w;
        st.junctions += n.kind == RoadNodeKind::junction;
        st.corners += n.kind == RoadNodeKind::bend;
        st.dead_ends += n.kind == RoadNodeKind::dead_end;
        st.exits += n.kind == RoadNodeKind::boundary;
    }
    if (stats) *stats = st;
    return net;
}

Sam sam_from_mask(const cv::Mat& mask, const FromMaskOptions& opt, FromMaskStats* stats) {
    FromMaskStats st;
    const RoadNetwork net = road_network_from_mask(mask, opt, &st);
    SamBuildOptions bo;
    bo.arm_offset_m = opt.node_k * (opt.free_space.empty() ? st.road_width_px : st.arm_width_px);
    bo.arm_fraction = opt.arm_fraction;
    bo.turn_threshold_deg = opt.turn_threshold_deg;
    bo.uturn_deg = opt.uturn_deg;
    Sam sam = build_sam(net, bo, &st.build);
    sam.props().image_width = mask.cols;
    sam.props().image_height = mask.rows;
    if (stats) *stats = st;
    return sam;
}

}  // namespace sam::osm
