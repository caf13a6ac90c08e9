#include "sam/eval/match.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include "sam/eval/hungarian.hpp"
#include "sam/graph/union_find.hpp"

namespace sam::eval {

double default_radius(std::string_view map_type) { return map_type == "satellite" ? 50.0 : 20.0; }

namespace {

double dist(const Point& p, const Point& q) { return std::hypot(p.x - q.x, p.y - q.y); }

// Pairs (a, b) closer than radius, found through a grid of radius-sized cells.
std::vector<std::pair<int, int>> near_pairs(const std::vector<Point>& a, const std::vector<Point>& b, double radius) {
    // Clamped before the conversion (1e308 / radius is no long long; NaN goes to the low end):
    // clamped points share far-off cells, and the distance test below still decides.
    auto cell = [&](double v) {
        constexpr double lim = 1e15;
        const double c = std::floor(v / radius);
        return static_cast<long long>(c > -lim ? std::min(c, lim) : -lim);
    };
    auto key = [](long long cx, long long cy) { return (static_cast<unsigned long long>(cx) << 32) ^ static_cast<unsigned long long>(cy & 0xffffffffLL); };
    std::unordered_map<unsigned long long, std::vector<int>> grid;
    for (std::size_t j = 0; j < b.size(); ++j) grid[key(cell(b[j].x), cell(b[j].y))].push_back(static_cast<int>(j));
    std::vector<std::pair<int, int>> out;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const long long cx = cell(a[i].x), cy = cell(a[i].y);
        for (long long dx = -1; dx <= 1; ++dx)
            for (long long dy = -1; dy <= 1; ++dy) {
                const auto it = grid.find(key(cx + dx, cy + dy));
                if (it == grid.end()) continue;
                for (int j : it->second)
                    if (dist(a[i], b[static_cast<std::size_t>(j)]) < radius) out.emplace_back(static_cast<int>(i), j);
            }
    }
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace

PointMatching match_points(const std::vector<Point>& a, const std::vector<Point>& b, double radius) {
    if (!(radius > 0.0) || !std::isfinite(radius)) throw std::invalid_argument("matching radius must be positive and finite");
    for (const auto* set : {&a, &b})
        for (const auto& p : *set)
            if (!std::isfinite(p.x) || !std::isfinite(p.y)) throw std::invalid_argument("matching: a point is not finite");

    PointMatching out;
    out.a_to_b.assign(a.size(), -1);
    out.b_to_a.assign(b.size(), -1);
    const auto near = near_pairs(a, b, radius);
    if (near.empty()) return out;

    // Components of the bipartite "closer than radius" graph: b indices offset by a.size().
    const int na = static_cast<int>(a.size());
    UnionFind uf(a.size() + b.size());
    for (const auto& [i, j] : near) uf.unite(i, na + j);
    std::vector<char> a_near(a.size(), 0), b_near(b.size(), 0);
    for (const auto& [i, j] : near) {
        a_near[static_cast<std::size_t>(i)] = 1;
        b_near[static_cast<std::size_t>(j)] = 1;
    }
    // Components keyed by their root, listed in increasing index order on both sides, so
    // that the result does not depend on hashing.
    std::unordered_map<int, std::pair<std::vector<int>, std::vector<int>>> comps;
    std::vector<int> roots;
    for (int i = 0; i < na; ++i) {
        if (!a_near[static_cast<std::size_t>(i)]) continue;
        const int r = uf.find(i);
        if (!comps.count(r)) roots.push_back(r);
        comps[r].first.push_back(i);
    }
    for (int j = 0; j < static_cast<int>(b.size()); ++j)
        if (b_near[static_cast<std::size_t>(j)]) comps[uf.find(na + j)].second.push_back(j);

    for (int r : roots) {
        const auto& [as, bs] = comps[r];
        if (as.size() == 1 && bs.size() == 1) {
            out.a_to_b[static_cast<std::size_t>(as[0])] = bs[0];
            out.b_to_a[static_cast<std::size_t>(bs[0])] = as[0];
            continue;
        }
        // Any far pair costs more than the sum of every possible in-radius pair, so the
        // optimum first maximises the number of in-radius pairs.
        const double far = radius * static_cast<double>(std::min(as.size(), bs.size()) + 1);
        CostMatrix cost(as.size(), bs.size(), far);
        for (std::size_t i = 0; i < as.size(); ++i)
            for (std::size_t j = 0; j < bs.size(); ++j) {
                const double d = dist(a[static_cast<std::size_t>(as[i])], b[static_cast<std::size_t>(bs[j])]);
                if (d < radius) cost.at(i, j) = d;
            }
        const Assignment sol = solve_assignment(cost);
        for (std::size_t i = 0; i < as.size(); ++i) {
            const int j = sol.row_to_col[i];
            if (j < 0 || !(cost.at(i, static_cast<std::size_t>(j)) < radius)) continue;
            out.a_to_b[static_cast<std::size_t>(as[i])] = bs[static_cast<std::size_t>(j)];
            out.b_to_a[static_cast<std::size_t>(bs[static_cast<std::size_t>(j)])] = as[i];
        }
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
        const int j = out.a_to_b[i];
        if (j < 0) continue;
        out.pairs.emplace_back(static_cast<int>(i), j);
        out.total_distance += dist(a[i], b[static_cast<std::size_t>(j)]);
    }
    return out;
}

NodeMatching match_nodes(const Sam& pred, const Sam& gt, NodeKind kind, double radius) {
    std::vector<Point> a, b;
    std::vector<NodeId> av, bv;
    for (auto v : pred.nodes())
        if (pred.node(v).kind == kind) {
            a.push_back({pred.node(v).x, pred.node(v).y});
            av.push_back(v);
        }
    for (auto v : gt.nodes())
        if (gt.node(v).kind == kind) {
            b.push_back({gt.node(v).x, gt.node(v).y});
            bv.push_back(v);
        }
    const PointMatching m = match_points(a, b, radius);
    NodeMatching out;
    out.pred_to_gt.assign(pred.num_nodes(), std::nullopt);
    out.gt_to_pred.assign(gt.num_nodes(), std::nullopt);
    out.pred_count = a.size();
    out.gt_count = b.size();
    for (const auto& [i, j] : m.pairs) {
        const NodeId p = av[static_cast<std::size_t>(i)], g = bv[static_cast<std::size_t>(j)];
        out.pairs.emplace_back(p, g);
        out.pred_to_gt[p] = g;
        out.gt_to_pred[g] = p;
    }
    return out;
}

}  // namespace sam::eval
