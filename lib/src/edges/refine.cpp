#include "sam/edges/refine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <queue>
#include <set>
#include <tuple>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "sam/graph/geometry.hpp"

namespace sam::edges {

FreeSpace::FreeSpace(const cv::Mat& bgr, const FreeSpaceOptions& o) : m_cell(o.cell_px), m_snap(o.snap_px) {
    if (bgr.empty()) return;
    if (bgr.depth() != CV_8U) throw std::invalid_argument("free space: the map must be 8-bit");
    if (o.cell_px < 1 || o.dilate_px < 0 || o.ink_threshold < 0 || o.ink_threshold > 256 || !(o.snap_px >= 0))
        throw std::invalid_argument("free space: option out of range");
    cv::Mat grey;
    switch (bgr.channels()) {
        case 1: grey = bgr; break;
        case 3: cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY); break;
        case 4: cv::cvtColor(bgr, grey, cv::COLOR_BGRA2GRAY); break;
        default: throw std::invalid_argument("free space: the map must have 1, 3 or 4 channels");
    }
    cv::Mat ink = grey < o.ink_threshold;  // 255 where ink
    if (o.dilate_px > 0) {
        const int k = 2 * o.dilate_px + 1;
        cv::dilate(ink, ink, cv::getStructuringElement(cv::MORPH_RECT, {k, k}));
    }
    const int w = (ink.cols + m_cell - 1) / m_cell, h = (ink.rows + m_cell - 1) / m_cell;
    m_blocked = cv::Mat::zeros(h, w, CV_8U);
    for (int y = 0; y < ink.rows; ++y) {
        const auto* row = ink.ptr<unsigned char>(y);
        auto* cells = m_blocked.ptr<unsigned char>(y / m_cell);
        for (int x = 0; x < ink.cols; ++x)
            if (row[x]) cells[x / m_cell] = 1;
    }
}

double FreeSpace::blocked_fraction() const {
    if (m_blocked.empty()) return 0.0;
    return static_cast<double>(cv::countNonZero(m_blocked)) / static_cast<double>(m_blocked.total());
}

bool FreeSpace::blocked(cv::Point2d p) const {
    if (m_blocked.empty() || !std::isfinite(p.x) || !std::isfinite(p.y)) return true;
    const int cx = static_cast<int>(std::floor(p.x / m_cell)), cy = static_cast<int>(std::floor(p.y / m_cell));
    if (cx < 0 || cy < 0 || cx >= m_blocked.cols || cy >= m_blocked.rows) return true;
    return m_blocked.at<unsigned char>(cy, cx) != 0;
}

bool FreeSpace::snap(int& cx, int& cy) const {
    auto free = [&](int x, int y) {
        return x >= 0 && y >= 0 && x < m_blocked.cols && y < m_blocked.rows && m_blocked.at<unsigned char>(y, x) == 0;
    };
    if (free(cx, cy)) return true;
    const int r = static_cast<int>(std::ceil(m_snap / m_cell));
    int best = std::numeric_limits<int>::max(), bx = 0, by = 0;
    for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
            const int d = dx * dx + dy * dy;
            if (d > r * r || d >= best || !free(cx + dx, cy + dy)) continue;
            best = d;
            bx = cx + dx;
            by = cy + dy;
        }
    if (best == std::numeric_limits<int>::max()) return false;
    cx = bx;
    cy = by;
    return true;
}

double FreeSpace::path_length(cv::Point2d a, cv::Point2d b, double max_length) const {
    constexpr double inf = std::numeric_limits<double>::infinity();
    if (m_blocked.empty() || !std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(b.x) || !std::isfinite(b.y))
        return std::numeric_limits<double>::quiet_NaN();
    int ax = static_cast<int>(std::floor(a.x / m_cell)), ay = static_cast<int>(std::floor(a.y / m_cell));
    int bx = static_cast<int>(std::floor(b.x / m_cell)), by = static_cast<int>(std::floor(b.y / m_cell));
    ax = std::clamp(ax, 0, m_blocked.cols - 1);
    ay = std::clamp(ay, 0, m_blocked.rows - 1);
    bx = std::clamp(bx, 0, m_blocked.cols - 1);
    by = std::clamp(by, 0, m_blocked.rows - 1);
    if (!snap(ax, ay) || !snap(bx, by)) return std::numeric_limits<double>::quiet_NaN();
    if (ax == bx && ay == by) return 0.0;
    const double budget = max_length / m_cell;  // in cells
    // A path no longer than the budget stays in the ellipse with foci a and b, so in its box.
    const double reach = std::max(0.0, budget) / 2.0 + 1.0;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min(ax, bx) - reach)));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min(ay, by) - reach)));
    const int x1 = std::min(m_blocked.cols - 1, static_cast<int>(std::ceil(std::max(ax, bx) + reach)));
    const int y1 = std::min(m_blocked.rows - 1, static_cast<int>(std::ceil(std::max(ay, by) + reach)));
    const int w = x1 - x0 + 1, h = y1 - y0 + 1;
    std::vector<double> g(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), inf);
    auto index = [&](int x, int y) { return static_cast<std::size_t>(y - y0) * static_cast<std::size_t>(w) + (x - x0); };
    auto octile = [&](int x, int y) {
        const double dx = std::abs(x - bx), dy = std::abs(y - by);
        return std::max(dx, dy) + (std::sqrt(2.0) - 1.0) * std::min(dx, dy);
    };
    // A* with the octile heuristic (consistent on the 8-grid); ties broken by cell index, so
    // the search is deterministic.
    using Item = std::pair<double, std::size_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    g[index(ax, ay)] = 0.0;
    open.emplace(octile(ax, ay), index(ax, ay));
    static const int dxs[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dys[8] = {0, 0, 1, -1, 1, -1, 1, -1};
    const std::size_t goal = index(bx, by);
    while (!open.empty()) {
        const auto [f, i] = open.top();
        open.pop();
        const int x = x0 + static_cast<int>(i % static_cast<std::size_t>(w));
        const int y = y0 + static_cast<int>(i / static_cast<std::size_t>(w));
        const double gi = g[i];
        if (f > gi + octile(x, y) + 1e-9) continue;  // stale entry
        if (f > budget + 1e-9) break;
        if (i == goal) return gi * m_cell;
        for (int d = 0; d < 8; ++d) {
            const int nx = x + dxs[d], ny = y + dys[d];
            if (nx < x0 || ny < y0 || nx > x1 || ny > y1) continue;
            if (m_blocked.at<unsigned char>(ny, nx)) continue;
            // No cutting a blocked corner diagonally.
            if (d >= 4 && (m_blocked.at<unsigned char>(y, nx) || m_blocked.at<unsigned char>(ny, x))) continue;
            const double ng = gi + (d >= 4 ? std::sqrt(2.0) : 1.0);
            const std::size_t j = index(nx, ny);
            if (ng + 1e-12 < g[j]) {
                g[j] = ng;
                open.emplace(ng + octile(nx, ny), j);
            }
        }
    }
    return inf;
}

double FreeSpace::detour(cv::Point2d a, cv::Point2d b, double max_ratio) const {
    const double straight = std::hypot(b.x - a.x, b.y - a.y);
    if (straight < 2.0 * m_cell) return 1.0;
    const double len = path_length(a, b, max_ratio * straight);
    if (std::isnan(len)) return len;
    if (std::isinf(len)) return len;
    return std::max(1.0, len / straight);
}

std::size_t nodes_on_ink(const FreeSpace& space, const Sam& sam) {
    std::size_t n = 0;
    for (auto v : sam.nodes())
        if (space.blocked({sam.node(v).x, sam.node(v).y})) ++n;
    return n;
}

RefineOptions refine_defaults(std::string_view map_type) {
    RefineOptions o;
    if (map_type == "satellite") {
        o.max_detour = 0;  // roads are not bounded by ink
        // With no free-space check nothing new leaves a changepoint alone, and on TuasSouth3 the
        // two that were had true ones under them (A recall .602 -> .592).
        o.drop_isolated = false;
        o.corridors = false;
    }
    if (map_type == "floorplan") o.space.ink_threshold = 50;
    return o;
}

std::size_t correct_turn_sides(Sam& sam, double side_threshold) {
    const auto& set = sam.behaviours();
    const int fwd = set.index_of("go-forward"), left = set.index_of("turn-left"), right = set.index_of("turn-right");
    if (fwd < 0 || left < 0 || right < 0) return 0;
    auto& g = sam.graph();
    std::size_t changed = 0;
    for (auto u : sam.nodes()) {
        const auto& p = sam.node(u);
        std::vector<EdgeId> out;
        for (auto e : boost::make_iterator_range(boost::out_edges(u, g))) out.push_back(e);
        for (auto e : out) {
            auto& ep = sam.edge(e);
            if ((ep.behaviour != left && ep.behaviour != right) || ep.slot < 0 || ep.slot > 1) continue;
            // The slot's heading from its go-forward edge, else the other slot's reversed (turns
            // are relabelled only, so the headings stay what they were).
            const auto h = slot_heading(sam, u, ep.slot, fwd, 1 - ep.slot);
            if (!h) continue;
            const auto& q = sam.node(sam.target(e));
            const double len = std::hypot(q.x - p.x, q.y - p.y);
            if (len <= 0) continue;
            const double dx = (q.x - p.x) / len, dy = (q.y - p.y) / len;
            // Image y points down: left of heading (hx, hy) on screen is (hy, -hx).
            const double side = dx * h->dy - dy * h->dx;
            int want = ep.behaviour;
            if (side > side_threshold) want = left;
            if (side < -side_threshold) want = right;
            if (want == ep.behaviour) continue;
            bool taken = false;
            for (auto f : out)
                if (f != e && sam.edge(f).slot == ep.slot && sam.edge(f).behaviour == want) taken = true;
            if (taken) continue;
            ep.behaviour = want;
            ++changed;
        }
    }
    return changed;
}

namespace {
struct Dir {
    double x = 0.0, y = 0.0;
};
Dir unit(double x, double y) {
    const double n = std::hypot(x, y);
    return n > 0 ? Dir{x / n, y / n} : Dir{};
}
}  // namespace

std::size_t complete_corridors(Sam& sam, const FreeSpace& space, const CorridorOptions& o) {
    if (!(o.max_angle_deg >= 0) || !(o.end_skip_px >= 0) || !(o.node_clearance_px >= 0))
        throw std::invalid_argument("corridor completion: option out of range");
    const auto& set = sam.behaviours();
    const int fwd = set.index_of("go-forward"), left = set.index_of("turn-left"), right = set.index_of("turn-right");
    if (fwd < 0 || space.empty()) return 0;
    auto& g = sam.graph();
    // Vertices are indices 0 .. n-1 (vecS), so a node's index is its NodeId.
    const std::size_t n = sam.num_nodes();
    std::vector<cv::Point2d> at(n);
    std::vector<bool> dest(n), has_out(n), open_fwd(2 * n, true);
    std::vector<std::optional<Dir>> heading(2 * n);  // per node and slot
    for (std::size_t i = 0; i < n; ++i) {
        const auto& p = sam.node(i);
        at[i] = {p.x, p.y};
        dest[i] = p.kind == NodeKind::destination;
        double sx[2] = {0, 0}, sy[2] = {0, 0};
        bool any[2] = {false, false};
        for (auto e : boost::make_iterator_range(boost::out_edges(i, g))) {
            has_out[i] = true;
            const auto& ep = sam.edge(e);
            if (ep.slot < 0 || ep.slot > 1) continue;
            const auto& q = sam.node(boost::target(e, g));
            const Dir t = unit(q.x - p.x, q.y - p.y);
            // Image y points down: a turn-left target lies at (hy, -hx) of heading h.
            Dir h;
            if (ep.behaviour == fwd) {
                h = {2 * t.x, 2 * t.y};
                open_fwd[2 * i + static_cast<std::size_t>(ep.slot)] = false;
            } else if (ep.behaviour == left) {
                h = {-t.y, t.x};
            } else if (ep.behaviour == right) {
                h = {t.y, -t.x};
            } else {
                continue;
            }
            sx[ep.slot] += h.x;
            sy[ep.slot] += h.y;
            any[ep.slot] = true;
        }
        for (int s = 0; s < 2; ++s) {
            const int from = any[s] ? s : 1 - s;
            if (!any[from]) continue;
            const double sign = from == s ? 1.0 : -1.0;
            const Dir h = unit(sign * sx[from], sign * sy[from]);
            if (h.x != 0 || h.y != 0) heading[2 * i + static_cast<std::size_t>(s)] = h;
        }
    }
    const double min_cos = std::cos(o.max_angle_deg * std::acos(-1.0) / 180.0);
    // The slot of node i that may take a go-forward edge in direction d, or -1.
    auto open_slot = [&](std::size_t i, Dir d) {
        if (dest[i]) return has_out[i] ? -1 : 0;
        if (!has_out[i]) return -1;
        int best = -1;
        double best_cos = -2;
        for (int s = 0; s < 2; ++s) {
            const auto k = 2 * i + static_cast<std::size_t>(s);
            if (!open_fwd[k] || !heading[k]) continue;
            const double c = heading[k]->x * d.x + heading[k]->y * d.y;
            if (c >= min_cos && c > best_cos) {
                best = s;
                best_cos = c;
            }
        }
        return best;
    };
    std::set<std::pair<std::size_t, std::size_t>> linked;
    for (auto e : boost::make_iterator_range(boost::edges(g)))
        linked.insert(std::minmax<std::size_t>(boost::source(e, g), boost::target(e, g)));
    struct Pair {
        double length;
        std::size_t a, b;
        bool operator<(const Pair& o) const { return std::tie(length, a, b) < std::tie(o.length, o.a, o.b); }
    };
    std::vector<Pair> pairs;
    for (std::size_t a = 0; a < n; ++a)
        for (std::size_t b = a + 1; b < n; ++b) {
            if (dest[a] && dest[b]) continue;
            const double len = std::hypot(at[b].x - at[a].x, at[b].y - at[a].y);
            if (!(len >= 1.0) || linked.count({a, b})) continue;
            const Dir d = unit(at[b].x - at[a].x, at[b].y - at[a].y);
            if (open_slot(a, d) < 0 || open_slot(b, {-d.x, -d.y}) < 0) continue;
            pairs.push_back({len, a, b});
        }
    std::sort(pairs.begin(), pairs.end());
    auto free_line = [&](cv::Point2d p, cv::Point2d q, double len) {
        const int steps = static_cast<int>(std::ceil(len));
        for (int k = 0; k <= steps; ++k) {
            const double t = static_cast<double>(k) / steps;
            if (t * len < o.end_skip_px || (1 - t) * len < o.end_skip_px) continue;
            if (space.blocked({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)})) return false;
        }
        return true;
    };
    auto clear_of_nodes = [&](std::size_t a, std::size_t b, double len) {
        const double dx = at[b].x - at[a].x, dy = at[b].y - at[a].y;
        for (std::size_t w = 0; w < n; ++w) {
            if (w == a || w == b) continue;
            const double t = ((at[w].x - at[a].x) * dx + (at[w].y - at[a].y) * dy) / (len * len);
            if (t <= 0 || t >= 1) continue;
            if (std::hypot(at[a].x + t * dx - at[w].x, at[a].y + t * dy - at[w].y) < o.node_clearance_px) return false;
        }
        return true;
    };
    std::size_t added = 0;
    for (const auto& pr : pairs) {
        const Dir d = unit(at[pr.b].x - at[pr.a].x, at[pr.b].y - at[pr.a].y);
        const int sa = open_slot(pr.a, d), sb = open_slot(pr.b, {-d.x, -d.y});
        if (sa < 0 || sb < 0) continue;
        if (!clear_of_nodes(pr.a, pr.b, pr.length) || !free_line(at[pr.a], at[pr.b], pr.length)) continue;
        const std::string id = "c" + std::to_string(added / 2);
        EdgeProps forth, back;
        forth.id = id;
        forth.behaviour = back.behaviour = fwd;
        forth.slot = sa;
        back.id = id + "r";
        back.slot = sb;
        sam.add_edge(pr.a, pr.b, std::move(forth));
        sam.add_edge(pr.b, pr.a, std::move(back));
        for (auto [i, s] : {std::pair{pr.a, sa}, std::pair{pr.b, sb}}) {
            open_fwd[2 * i + static_cast<std::size_t>(s)] = false;
            has_out[i] = true;
        }
        added += 2;
    }
    return added;
}

std::size_t drop_isolated_changepoints(Sam& sam) {
    const auto& g = sam.graph();
    std::size_t removed = 0;
    auto keep = [&](NodeId v) {
        const bool isolated = sam.node(v).kind == NodeKind::changepoint && boost::out_degree(v, g) == 0 &&
                              boost::in_degree(v, g) == 0;
        if (isolated) ++removed;
        return !isolated;
    };
    Sam kept = filter_nodes(sam, keep);
    if (removed > 0) sam = std::move(kept);
    return removed;
}

}  // namespace sam::edges
