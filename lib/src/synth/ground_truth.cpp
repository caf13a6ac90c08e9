#include "sam/synth/ground_truth.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

#include "geom.hpp"
#include "sam/error.hpp"
#include "sam/graph/validate.hpp"

namespace sam::synth {

namespace {
constexpr int kLeft = 0, kForward = 1, kRight = 2;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

std::vector<int> assign_behaviours(const std::vector<Vec2>& arms, int from) {
    std::vector<int> others;
    std::vector<double> theta;
    const Vec2 heading = -arms[static_cast<std::size_t>(from)];
    for (std::size_t j = 0; j < arms.size(); ++j) {
        if (static_cast<int>(j) == from) continue;
        others.push_back(static_cast<int>(j));
        theta.push_back(geom::signed_angle(heading, arms[j]) * 180.0 / std::numbers::pi);
    }
    if (others.size() > 3) throw Error("synth: a cluster has more than 4 arms");
    static const std::array<double, 3> canon{90.0, 0.0, -90.0};  // L, F, R
    std::array<int, 3> perm{0, 1, 2};
    std::array<int, 3> best{};
    double best_cost = std::numeric_limits<double>::infinity();
    // Every injective assignment of the others to the three behaviours (std::next_permutation
    // enumerates them in a fixed order, so ties resolve deterministically).
    do {
        double cost = 0;
        for (std::size_t i = 0; i < others.size(); ++i) cost += std::abs(theta[i] - canon[static_cast<std::size_t>(perm[i])]);
        if (cost < best_cost - 1e-9) { best_cost = cost; best = perm; }
    } while (std::next_permutation(perm.begin(), perm.end()));
    std::vector<int> out(arms.size(), -1);
    for (std::size_t i = 0; i < others.size(); ++i) out[static_cast<std::size_t>(others[i])] = best[i];
    return out;
}

GroundTruth derive_ground_truth(const World& w) {
    GroundTruth gt;
    const auto deg = junction_degrees(w);
    gt.chains.resize(w.corridors.size());
    auto add_node = [&](GtNode n) {
        gt.nodes.push_back(std::move(n));
        return static_cast<int>(gt.nodes.size()) - 1;
    };
    auto add_edge = [&](int s, int d, int b, int sign, int via) { gt.edges.push_back({s, d, b, sign, via}); };
    auto cluster_edges = [&](const std::vector<int>& nodes, const std::vector<Vec2>& arms, int via) {
        for (std::size_t i = 0; i < nodes.size(); ++i) {
            const auto b = assign_behaviours(arms, static_cast<int>(i));
            for (std::size_t j = 0; j < nodes.size(); ++j)
                if (j != i) add_edge(nodes[i], nodes[j], b[j], -1, via);
        }
    };

    // End nodes of every corridor: [c][0] at a, [c][1] at b.
    std::vector<std::array<int, 2>> ends(w.corridors.size(), {-1, -1});
    for (std::size_t c = 0; c < w.corridors.size(); ++c) {
        const Corridor& cc = w.corridors[c];
        const double len = polyline_length(cc.line);
        for (int e = 0; e < 2; ++e) {
            const int j = e == 0 ? cc.a : cc.b;
            GtNode n;
            n.corridor = static_cast<int>(c);
            n.s_centre = e == 0 ? 0.0 : len;
            n.dir = e == 0 ? 1 : -1;
            if (deg[static_cast<std::size_t>(j)] == 1) {
                n.kind = NodeKind::destination;
                n.width = cc.width;
                n.k = 0.5;
                n.axis = n.dir * polyline_tangent(cc.line, n.s_centre + n.dir * 0.5 * cc.width);
                n.role = w.junctions[static_cast<std::size_t>(j)].exit ? "exit" : "dead-end";
            } else {
                double wmax = 0;
                for (const auto& o : w.corridors) if (o.a == j || o.b == j) wmax = std::max(wmax, o.width);
                n.kind = NodeKind::changepoint;
                n.width = wmax;
                n.axis = n.dir * polyline_tangent(cc.line, n.s_centre + n.dir * w.node_k * wmax);
                n.role = deg[static_cast<std::size_t>(j)] == 2 ? "corner" : "arm";
            }
            ends[c][static_cast<std::size_t>(e)] = add_node(n);
        }
    }
    // Junction and corner clusters.
    for (std::size_t j = 0; j < w.junctions.size(); ++j) {
        if (deg[j] < 2) continue;
        std::vector<int> nodes;
        std::vector<Vec2> arms;
        for (std::size_t c = 0; c < w.corridors.size(); ++c) {
            const Corridor& cc = w.corridors[c];
            for (int e = 0; e < 2; ++e) {
                if ((e == 0 ? cc.a : cc.b) != static_cast<int>(j)) continue;
                nodes.push_back(ends[c][static_cast<std::size_t>(e)]);
                arms.push_back(e == 0 ? polyline_tangent(cc.line, 0.0) : -polyline_tangent(cc.line, polyline_length(cc.line)));
            }
        }
        gt.centres.push_back(w.junctions[j].p);
        const int via = static_cast<int>(gt.centres.size()) - 1;
        for (int n : nodes) gt.nodes[static_cast<std::size_t>(n)].cluster = via;
        cluster_edges(nodes, arms, via);
    }
    // Door clusters, and the chains along each corridor.
    std::vector<std::vector<int>> doors_of(w.corridors.size());
    for (std::size_t d = 0; d < w.doors.size(); ++d) doors_of[static_cast<std::size_t>(w.doors[d].corridor)].push_back(static_cast<int>(d));
    for (std::size_t c = 0; c < w.corridors.size(); ++c) {
        const Corridor& cc = w.corridors[c];
        auto& ds = doors_of[c];
        std::sort(ds.begin(), ds.end(), [&](int a, int b) { return w.doors[static_cast<std::size_t>(a)].s < w.doors[static_cast<std::size_t>(b)].s; });
        auto& chain = gt.chains[c];
        chain.push_back(ends[c][0]);
        for (int di : ds) {
            const Door& d = w.doors[static_cast<std::size_t>(di)];
            const Room& room = w.rooms[static_cast<std::size_t>(d.room)];
            const Vec2 centre = polyline_point(cc.line, d.s);
            const Vec2 t = polyline_tangent(cc.line, d.s);
            const Vec2 nrm = geom::perp(t) * d.side;
            gt.centres.push_back(centre);
            const int via = static_cast<int>(gt.centres.size()) - 1;
            GtNode a;
            a.door = di;
            a.corridor = static_cast<int>(c);
            a.s_centre = d.s;
            a.dir = -1;
            a.width = cc.width;
            a.axis = -t;
            a.cluster = via;
            a.role = "door";
            GtNode b = a;
            b.dir = 1;
            b.axis = t;
            GtNode stem;
            stem.fixed = centre + nrm * (cc.width / 2 + w.wall + 0.4);
            stem.axis = nrm;
            stem.cluster = via;
            stem.role = "door-stem";
            stem.door = di;
            GtNode dest;
            dest.kind = NodeKind::destination;
            // A little beyond the room centre, away from the door (annotators click into the room).
            double hv = 0;
            for (const auto& p : room.poly) hv = std::max(hv, std::abs((p - room.centre).dot(nrm)));
            dest.fixed = room.centre + nrm * (0.2 * hv);
            dest.axis = -nrm;
            dest.role = "room";
            dest.door = di;
            const int na = add_node(a), nb = add_node(b), ns = add_node(stem), nd = add_node(dest);
            cluster_edges({na, nb, ns}, {-t, t, nrm}, via);
            add_edge(ns, nd, kForward, 1, -1);
            add_edge(nd, ns, kForward, 1, -1);
            chain.push_back(na);
            chain.push_back(nb);
        }
        chain.push_back(ends[c][1]);
        // Go-forward links between consecutive clusters along the corridor.
        for (std::size_t i = 0; i + 1 < chain.size(); i += 2) {
            add_edge(chain[i], chain[i + 1], kForward, 1, -1);
            add_edge(chain[i + 1], chain[i], kForward, 1, -1);
        }
    }
    (void)kLeft;
    (void)kRight;
    return gt;
}

int heading_slot(const Vec2& h) {
    const double a = std::atan2(-h.y(), h.x()) * 180.0 / std::numbers::pi;
    return (a >= -150.0 && a < 30.0) ? 0 : 1;
}

PlacedGroundTruth place_ground_truth(const GroundTruth& gt, const World& w, const Transform& T, const PlaceOptions& o) {
    PlacedGroundTruth out;
    const std::size_t n = gt.nodes.size();
    std::vector<Vec2> world(n), pixel(n);
    std::vector<double> s_of(n, kNaN);
    GraphProps image;
    image.image_width = o.image_width;
    image.image_height = o.image_height;
    const bool bounded = o.image_width > 0 && o.image_height > 0;
    auto inside = [&](const Vec2& p, double border) {
        return inside_image(image, p.x() - border, p.y() - border) && inside_image(image, p.x() + border, p.y() + border);
    };
    // Every broken rule is collected (not only the first), so that a renderer can leave out
    // all the features involved at once.
    std::vector<std::pair<int, int>> conflicts;
    std::string first;
    auto conflict = [&](std::size_t a, std::size_t b, const std::string& what) {
        if (conflicts.empty()) first = what;
        conflicts.emplace_back(static_cast<int>(a), static_cast<int>(b));
    };
    auto role = [&](std::size_t i) { return gt.nodes[i].role; };
    for (std::size_t i = 0; i < n; ++i) {
        const GtNode& g = gt.nodes[i];
        if (g.corridor < 0) {
            world[i] = g.fixed;
        } else {
            const Corridor& c = w.corridors[static_cast<std::size_t>(g.corridor)];
            const double len = polyline_length(c.line);
            const Vec2 pc = polyline_point(c.line, g.s_centre);
            const Vec2 nrm = geom::perp(polyline_tangent(c.line, g.s_centre));
            const double k = g.k >= 0 ? g.k : w.node_k;
            const double r_px = k * g.width * T.direction(pc, nrm).norm();
            const Vec2 qc = T.to_pixel(pc);
            auto f = [&](double s) { return (T.to_pixel(polyline_point(c.line, s)) - qc).norm() - r_px; };
            double lo = g.s_centre, hi = g.dir > 0 ? len : 0.0;
            if (f(hi) < 0) {
                conflict(i, i, "synth: corridor too short for its changepoints in this rendering (" + g.role + " node)");
                lo = hi;
            }
            for (int it = 0; it < 50; ++it) {
                const double mid = (lo + hi) / 2;
                (f(mid) < 0 ? lo : hi) = mid;
            }
            s_of[i] = (lo + hi) / 2;
            if (bounded && !inside(T.to_pixel(polyline_point(c.line, s_of[i])), 0.0)) {
                // Further along the corridor, away from the cluster centre, to the first point
                // border_px inside the image, else to the first inside at all (steps of 1/400
                // of the rest: deterministic).
                const double end = g.dir > 0 ? len : 0.0, step = (end - s_of[i]) / 400.0;
                double barely = kNaN;
                for (int q = 1; q <= 400; ++q) {
                    const double s = s_of[i] + step * q;
                    const Vec2 p = T.to_pixel(polyline_point(c.line, s));
                    if (inside(p, o.border_px)) {
                        barely = kNaN;
                        s_of[i] = s;
                        break;
                    }
                    if (std::isnan(barely) && inside(p, 0.0)) barely = s;
                }
                if (!std::isnan(barely)) s_of[i] = barely;
            }
            world[i] = polyline_point(c.line, s_of[i]);
        }
        pixel[i] = T.to_pixel(world[i]);
        if (bounded && !inside(pixel[i], 0.0))
            conflict(i, i, "synth: " + g.role + " node outside the " + std::to_string(o.image_width) + " x " +
                               std::to_string(o.image_height) + " image");
    }
    // Spacing: nodes keep their order along each corridor and stay apart.
    for (const auto& chain : gt.chains) {
        for (std::size_t i = 0; i + 1 < chain.size(); ++i) {
            const auto a = static_cast<std::size_t>(chain[i]), b = static_cast<std::size_t>(chain[i + 1]);
            if (!(s_of[a] < s_of[b]))
                conflict(a, b, "synth: changepoints " + role(a) + ", " + role(b) + " out of order along a corridor");
            else if ((pixel[a] - pixel[b]).norm() < o.min_gap_px)
                conflict(a, b, "synth: changepoints " + role(a) + ", " + role(b) + " closer than the minimum gap (" +
                                   std::to_string((pixel[a] - pixel[b]).norm()) + " px)");
        }
    }
    for (const auto& e : gt.edges) {
        const auto a = static_cast<std::size_t>(e.src), b = static_cast<std::size_t>(e.dst);
        if ((pixel[a] - pixel[b]).norm() < o.min_gap_px)
            conflict(a, b, "synth: cluster nodes " + role(a) + " -> " + role(b) + " closer than the minimum gap (" +
                               std::to_string((pixel[a] - pixel[b]).norm()) + " px)");
    }
    if (!conflicts.empty()) {
        const std::string what = conflicts.size() == 1 ? first : first + " and " + std::to_string(conflicts.size() - 1) + " more";
        throw PlacementError(what, std::move(conflicts));
    }

    Sam& sam = out.sam;
    for (std::size_t i = 0; i < n; ++i) {
        NodeProps p;
        p.id = "n" + std::to_string(i);
        p.kind = gt.nodes[i].kind;
        p.x = pixel[i].x();
        p.y = pixel[i].y();
        p.geo_x = world[i].x();
        p.geo_y = world[i].y();
        p.extra["role"] = gt.nodes[i].role;
        sam.add_node(std::move(p));
    }
    std::map<std::pair<int, int>, Vec2> via;
    for (std::size_t k = 0; k < gt.edges.size(); ++k) {
        const GtEdge& e = gt.edges[k];
        const GtNode& src = gt.nodes[static_cast<std::size_t>(e.src)];
        int slot = 0;
        if (src.kind == NodeKind::changepoint)
            slot = heading_slot(T.direction(world[static_cast<std::size_t>(e.src)], src.axis * e.sign));
        sam.add_edge(static_cast<NodeId>(e.src), static_cast<NodeId>(e.dst), e.behaviour, slot, "e" + std::to_string(k));
        via[{e.src, e.dst}] = e.via >= 0 ? T.to_pixel(gt.centres[static_cast<std::size_t>(e.via)]) : Vec2(kNaN, kNaN);
    }
    for (auto e : sam.edges()) out.via.push_back(via.at({static_cast<int>(sam.source(e)), static_cast<int>(sam.target(e))}));
    out.world = world;
    return out;
}

}  // namespace sam::synth
