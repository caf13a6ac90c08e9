// OSM ways -> clipped, simplified, consolidated road network (docs/osm.md).
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include "sam/error.hpp"
#include "sam/graph/union_find.hpp"
#include "sam/osm/osm.hpp"

namespace sam::osm {
namespace {

GeoPoint lerp(const GeoPoint& a, const GeoPoint& b, double t) {
    return {a.mx + t * (b.mx - a.mx), a.my + t * (b.my - a.my), a.px + t * (b.px - a.px), a.py + t * (b.py - a.py)};
}
double mdist(const GeoPoint& a, const GeoPoint& b) {
    return std::hypot(a.mx - b.mx, a.my - b.my);
}

// Liang-Barsky: the parameter range [t0, t1] of a -> b inside the rectangle, if any.
bool clip(double ax, double ay, double bx, double by, double xmin, double ymin, double xmax, double ymax, double& t0,
          double& t1) {
    t0 = 0.0;
    t1 = 1.0;
    const double dx = bx - ax, dy = by - ay;
    const double p[4] = {-dx, dx, -dy, dy};
    const double q[4] = {ax - xmin, xmax - ax, ay - ymin, ymax - ay};
    for (int i = 0; i < 4; ++i) {
        if (p[i] == 0.0) {
            if (q[i] < 0.0) return false;
        } else {
            const double r = q[i] / p[i];
            if (p[i] < 0.0)
                t0 = std::max(t0, r);
            else
                t1 = std::min(t1, r);
        }
    }
    return t0 <= t1;
}

struct Vertex {
    GeoPoint pos;
    std::int64_t osm = 0;  // 0 = boundary vertex made by clipping
};

struct Segment {
    int a = -1, b = -1;
    bool fwd = true, bwd = true;  // a->b, b->a allowed
    int way = -1;
};

void reverse_road(Road& r) {
    std::reverse(r.line.begin(), r.line.end());
    std::swap(r.from, r.to);
    std::swap(r.forward, r.backward);
}

double turn_deg_px(const GeoPoint& a, const GeoPoint& b, const GeoPoint& c) {
    // Upright image (y up): counter-clockwise positive.
    const double ux = b.px - a.px, uy = -(b.py - a.py), vx = c.px - b.px, vy = -(c.py - b.py);
    return std::atan2(ux * vy - uy * vx, ux * vx + uy * vy) * 180.0 / 3.14159265358979323846;
}

// The point at arc length s along a line (clamped).
GeoPoint at_length(const std::vector<GeoPoint>& line, const std::vector<double>& cum, double s) {
    if (s <= 0) return line.front();
    if (s >= cum.back()) return line.back();
    const auto it = std::upper_bound(cum.begin(), cum.end(), s);
    const std::size_t i = static_cast<std::size_t>(it - cum.begin());  // cum[i-1] <= s < cum[i]
    const double seg = cum[i] - cum[i - 1];
    return lerp(line[i - 1], line[i], seg > 0 ? (s - cum[i - 1]) / seg : 0.0);
}

std::vector<double> cumulative(const std::vector<GeoPoint>& line) {
    std::vector<double> cum(line.size(), 0.0);
    for (std::size_t i = 1; i < line.size(); ++i) cum[i] = cum[i - 1] + mdist(line[i - 1], line[i]);
    return cum;
}

// Splices roads through nodes that have exactly two road ends of different roads (shape
// points left by consolidation or clipping), then drops nodes without roads.
void splice_pass_through(RoadNetwork& net) {
    std::vector<bool> dead(net.roads.size(), false);
    // Road ends at each node, kept up to date while splicing (linear in the network size).
    std::vector<std::vector<std::size_t>> ends_at(net.nodes.size());
    for (std::size_t r = 0; r < net.roads.size(); ++r) {
        ends_at[static_cast<std::size_t>(net.roads[r].from)].push_back(r);
        ends_at[static_cast<std::size_t>(net.roads[r].to)].push_back(r);
    }
    for (std::size_t k = 0; k < net.nodes.size(); ++k) {
        if (net.nodes[k].kind != RoadNodeKind::junction) continue;
        const auto& ends = ends_at[k];
        if (ends.size() != 2 || ends[0] == ends[1]) continue;
        const std::size_t ra = ends[0], rb = ends[1];
        Road a = net.roads[ra], b = net.roads[rb];
        if (a.to != static_cast<int>(k)) reverse_road(a);
        if (b.from != static_cast<int>(k)) reverse_road(b);
        Road m = a;
        m.line.insert(m.line.end(), b.line.begin() + 1, b.line.end());
        m.to = b.to;
        m.forward = a.forward && b.forward;
        m.backward = a.backward && b.backward;
        if (m.name.empty()) m.name = b.name;
        // The far end of b now belongs to the merged road ra.
        auto& far = ends_at[static_cast<std::size_t>(b.to)];
        for (auto& e : far)
            if (e == rb) {
                e = ra;
                break;
            }
        net.roads[ra] = std::move(m);
        dead[rb] = true;
        ends_at[k].clear();
    }
    std::vector<Road> roads;
    for (std::size_t r = 0; r < net.roads.size(); ++r)
        if (!dead[r] && (net.roads[r].forward || net.roads[r].backward)) roads.push_back(std::move(net.roads[r]));
    net.roads = std::move(roads);
    // Drop nodes no road touches, renumbering.
    std::vector<int> used(net.nodes.size(), 0);
    for (const auto& r : net.roads) used[static_cast<std::size_t>(r.from)] = used[static_cast<std::size_t>(r.to)] = 1;
    std::vector<int> remap(net.nodes.size(), -1);
    std::vector<RoadNode> nodes;
    for (std::size_t k = 0; k < net.nodes.size(); ++k)
        if (used[k]) {
            remap[k] = static_cast<int>(nodes.size());
            nodes.push_back(std::move(net.nodes[k]));
        }
    net.nodes = std::move(nodes);
    for (auto& r : net.roads) {
        r.from = remap[static_cast<std::size_t>(r.from)];
        r.to = remap[static_cast<std::size_t>(r.to)];
    }
}

// Appends road to out cut at the vertices `cuts` (sorted indices into road.line, interior),
// each cut becoming a new node of `kind`; no cuts appends the road unchanged.
void split_road(RoadNetwork& net, Road road, const std::vector<std::size_t>& cuts, RoadNodeKind kind,
                std::vector<Road>& out) {
    if (cuts.empty()) {
        out.push_back(std::move(road));
        return;
    }
    std::size_t start = 0;
    int from = road.from;
    for (std::size_t k = 0; k <= cuts.size(); ++k) {
        const std::size_t end = k < cuts.size() ? cuts[k] : road.line.size() - 1;
        int to = road.to;
        if (k < cuts.size()) {
            RoadNode cut;
            cut.kind = kind;
            cut.pos = road.line[end];
            to = static_cast<int>(net.nodes.size());
            net.nodes.push_back(cut);
        }
        Road piece = road;
        piece.line.assign(road.line.begin() + static_cast<long>(start), road.line.begin() + static_cast<long>(end) + 1);
        piece.from = from;
        piece.to = to;
        out.push_back(std::move(piece));
        from = to;
        start = end;
    }
}

void split_bends(RoadNetwork& net, const NetworkOptions& opt) {
    if (opt.bend_angle_deg <= 0) return;
    std::vector<Road> out;
    for (auto& road : net.roads) {
        const auto cum = cumulative(road.line);
        const double len = cum.back();
        const double w = opt.bend_window_m;
        struct Cand {
            std::size_t i;
            double turn;
        };
        std::vector<Cand> cands;
        for (std::size_t i = 1; i + 1 < road.line.size(); ++i) {
            if (cum[i] < opt.bend_min_end_m || len - cum[i] < opt.bend_min_end_m) continue;
            const GeoPoint before = at_length(road.line, cum, cum[i] - w);
            const GeoPoint after = at_length(road.line, cum, cum[i] + w);
            const double t = turn_deg_px(before, road.line[i], after);
            if (std::abs(t) >= opt.bend_angle_deg) cands.push_back({i, t});
        }
        // Non-maximum suppression: the sharpest vertex of each bend, bends 2 windows apart.
        std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) {
            return std::abs(a.turn) != std::abs(b.turn) ? std::abs(a.turn) > std::abs(b.turn) : a.i < b.i;
        });
        std::vector<std::size_t> chosen;
        for (const auto& c : cands) {
            bool near = false;
            for (auto j : chosen) near = near || std::abs(cum[j] - cum[c.i]) < 2.0 * w;
            if (!near) chosen.push_back(c.i);
        }
        std::sort(chosen.begin(), chosen.end());
        split_road(net, std::move(road), chosen, RoadNodeKind::bend, out);
    }
    net.roads = std::move(out);
}

// Distance of p from the segment a-b, metres.
double seg_dist(const GeoPoint& p, const GeoPoint& a, const GeoPoint& b) {
    const double dx = b.mx - a.mx, dy = b.my - a.my, l2 = dx * dx + dy * dy;
    double t = l2 > 0 ? ((p.mx - a.mx) * dx + (p.my - a.my) * dy) / l2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    return std::hypot(a.mx + t * dx - p.mx, a.my + t * dy - p.my);
}

// Douglas-Peucker: the vertices (indices into line) where waypoints go.
void curve_splits(const std::vector<GeoPoint>& line, std::size_t i0, std::size_t i1, double max_dev,
                  std::vector<std::size_t>& out) {
    if (i1 <= i0 + 1) return;
    double worst = 0;
    std::size_t wi = i0;
    for (std::size_t i = i0 + 1; i < i1; ++i) {
        const double d = seg_dist(line[i], line[i0], line[i1]);
        if (d > worst) {
            worst = d;
            wi = i;
        }
    }
    if (worst <= max_dev) return;
    curve_splits(line, i0, wi, max_dev, out);
    out.push_back(wi);
    curve_splits(line, wi, i1, max_dev, out);
}

void split_curves(RoadNetwork& net, const NetworkOptions& opt) {
    if (opt.max_deviation_m <= 0) return;
    std::vector<Road> out;
    for (auto& road : net.roads) {
        std::vector<std::size_t> cuts;
        curve_splits(road.line, 0, road.line.size() - 1, opt.max_deviation_m, cuts);
        split_road(net, std::move(road), cuts, RoadNodeKind::waypoint, out);
    }
    net.roads = std::move(out);
}

}  // namespace

void simplify_road_network(RoadNetwork& net, const NetworkOptions& opt) {
    splice_pass_through(net);
    split_bends(net, opt);
    split_curves(net, opt);
}

const char* to_string(RoadNodeKind kind) {
    switch (kind) {
        case RoadNodeKind::junction:
            return "junction";
        case RoadNodeKind::bend:
            return "bend";
        case RoadNodeKind::dead_end:
            return "dead-end";
        case RoadNodeKind::boundary:
            return "boundary";
        case RoadNodeKind::destination:
            return "destination";
        case RoadNodeKind::waypoint:
            return "waypoint";
    }
    return "?";
}

double Road::length_m() const {
    double s = 0;
    for (std::size_t i = 1; i < line.size(); ++i) s += mdist(line[i - 1], line[i]);
    return s;
}

std::size_t RoadNetwork::junction_count() const {
    std::size_t n = 0;
    for (const auto& k : nodes) n += k.kind == RoadNodeKind::junction;
    return n;
}

RoadNetwork build_road_network(const OsmData& data, const GeoFrame& frame, const NetworkOptions& opt) {
    const auto& ref = frame.reference();
    const double xmax = ref.width - 1, ymax = ref.height - 1;

    // 1. Vertices and clipped segments.
    std::vector<Vertex> verts;
    std::unordered_map<std::int64_t, int> vert_of;                   // OSM node -> vertex (inside only)
    std::unordered_map<std::int64_t, std::optional<GeoPoint>> proj;  // OSM node -> projection
    auto project = [&](std::int64_t id) -> std::optional<GeoPoint> {
        if (auto it = proj.find(id); it != proj.end()) return it->second;
        std::optional<GeoPoint> p;
        if (auto it = data.locations.find(id); it != data.locations.end()) {
            GeoPoint g;
            if (frame.lonlat_to_metric(it->second.first, it->second.second, g.mx, g.my) &&
                frame.lonlat_to_pixel(it->second.first, it->second.second, g.px, g.py))
                p = g;
        }
        proj[id] = p;
        return p;
    };
    auto vertex = [&](std::int64_t id, const GeoPoint& p) {
        if (auto it = vert_of.find(id); it != vert_of.end()) return it->second;
        verts.push_back({p, id});
        return vert_of[id] = static_cast<int>(verts.size() - 1);
    };
    std::vector<Segment> segs;
    std::map<std::pair<int, int>, std::size_t> seg_of;  // unordered vertex pair -> segment
    auto add_seg = [&](int a, int b, bool fwd, bool bwd, int way) {
        if (a == b) return;
        const auto key = std::minmax(a, b);
        if (auto it = seg_of.find(key); it != seg_of.end()) {
            // The same stretch in two ways: allow what either allows.
            Segment& s = segs[it->second];
            if (s.a == a) {
                s.fwd = s.fwd || fwd;
                s.bwd = s.bwd || bwd;
            } else {
                s.fwd = s.fwd || bwd;
                s.bwd = s.bwd || fwd;
            }
            return;
        }
        seg_of[key] = segs.size();
        segs.push_back({a, b, fwd, bwd, way});
    };
    bool any_projected = false;
    for (std::size_t w = 0; w < data.ways.size(); ++w) {
        const auto& way = data.ways[w];
        const bool fwd = way.oneway >= 0, bwd = way.oneway <= 0;
        for (std::size_t i = 0; i + 1 < way.nodes.size(); ++i) {
            const std::int64_t ia = way.nodes[i], ib = way.nodes[i + 1];
            if (ia == ib) continue;
            const auto pa = project(ia), pb = project(ib);
            if (!pa || !pb) continue;  // missing node: the way is broken there
            any_projected = true;
            double t0 = 0, t1 = 1;
            if (!clip(pa->px, pa->py, pb->px, pb->py, 0.0, 0.0, xmax, ymax, t0, t1)) continue;
            if (t1 - t0 <= 0.0 && (t0 > 0.0 && t1 < 1.0)) continue;  // touches a corner only
            int va, vb;
            if (t0 <= 0.0)
                va = vertex(ia, *pa);
            else {
                verts.push_back({lerp(*pa, *pb, t0), 0});
                va = static_cast<int>(verts.size() - 1);
            }
            if (t1 >= 1.0)
                vb = vertex(ib, *pb);
            else {
                verts.push_back({lerp(*pa, *pb, t1), 0});
                vb = static_cast<int>(verts.size() - 1);
            }
            add_seg(va, vb, fwd, bwd, static_cast<int>(w));
        }
    }
    if (segs.empty()) {
        std::ostringstream m;
        if (!any_projected)
            m << "the OSM data has no road (of the selected highway classes) with node locations";
        else
            m << "no overlap between the OSM roads and the image: no road lies inside the " << ref.width << " x "
              << ref.height << " px image";
        throw Error(m.str());
    }

    // 2. Adjacency and endpoints (a vertex where the road network does not just pass through).
    const std::size_t nv = verts.size();
    std::vector<std::vector<std::size_t>> inc(nv);
    for (std::size_t s = 0; s < segs.size(); ++s) {
        inc[static_cast<std::size_t>(segs[s].a)].push_back(s);
        inc[static_cast<std::size_t>(segs[s].b)].push_back(s);
    }
    auto other = [&](std::size_t s, int v) { return segs[s].a == v ? segs[s].b : segs[s].a; };
    std::vector<bool> endpoint(nv, false);
    for (std::size_t v = 0; v < nv; ++v) endpoint[v] = verts[v].osm == 0 || inc[v].size() != 2;

    // 3. Sections: maximal chains between endpoints (degree-2 shape points removed).
    struct Section {
        std::vector<int> verts;
        bool fwd = true, bwd = true;
        int way = -1;
    };
    std::vector<Section> sections;
    std::vector<bool> used(segs.size(), false);
    for (std::size_t v0 = 0; v0 < nv; ++v0) {
        if (!endpoint[v0]) continue;
        for (std::size_t s0 : inc[v0]) {
            if (used[s0]) continue;
            Section sec;
            sec.way = segs[s0].way;
            int v = static_cast<int>(v0);
            std::size_t s = s0;
            sec.verts.push_back(v);
            while (true) {
                used[s] = true;
                const bool along = segs[s].a == v;  // travelling a -> b
                sec.fwd = sec.fwd && (along ? segs[s].fwd : segs[s].bwd);
                sec.bwd = sec.bwd && (along ? segs[s].bwd : segs[s].fwd);
                v = other(s, v);
                sec.verts.push_back(v);
                if (endpoint[static_cast<std::size_t>(v)]) break;
                const auto& vi = inc[static_cast<std::size_t>(v)];
                const std::size_t next = vi[0] == s ? vi[1] : vi[0];
                if (used[next]) break;
                s = next;
            }
            sections.push_back(std::move(sec));
        }
    }
    // Segments left are isolated rings without an endpoint: not part of a network; skipped.

    // 4. Junction consolidation (osmnx consolidate_intersections, rebuild_graph=True): buffer
    // junctions by the tolerance, merge overlapping buffers, then split each merged group into
    // the parts the roads within it connect.
    std::vector<int> cand;  // vertices that are junctions: >= 3 distinct neighbours
    for (std::size_t v = 0; v < nv; ++v) {
        if (verts[v].osm == 0) continue;
        std::set<int> nb;
        for (auto s : inc[v]) nb.insert(other(s, static_cast<int>(v)));
        if (nb.size() >= 3) cand.push_back(static_cast<int>(v));
    }
    std::unordered_map<int, int> cand_index;
    for (std::size_t i = 0; i < cand.size(); ++i) cand_index[cand[i]] = static_cast<int>(i);
    UnionFind buffers(cand.size());
    const double merge = 2.0 * opt.tolerance_m;
    if (merge > 0) {
        // Grid hashing keeps this linear for large extracts.
        std::map<std::pair<long, long>, std::vector<int>> grid;
        auto cell = [&](const GeoPoint& p) {
            return std::pair<long, long>{static_cast<long>(std::floor(p.mx / merge)),
                                         static_cast<long>(std::floor(p.my / merge))};
        };
        for (std::size_t i = 0; i < cand.size(); ++i)
            grid[cell(verts[static_cast<std::size_t>(cand[i])].pos)].push_back(static_cast<int>(i));
        for (std::size_t i = 0; i < cand.size(); ++i) {
            const auto c = cell(verts[static_cast<std::size_t>(cand[i])].pos);
            for (long dx = -1; dx <= 1; ++dx)
                for (long dy = -1; dy <= 1; ++dy) {
                    auto it = grid.find({c.first + dx, c.second + dy});
                    if (it == grid.end()) continue;
                    for (int j : it->second)
                        if (j > static_cast<int>(i) &&
                            mdist(verts[static_cast<std::size_t>(cand[i])].pos,
                                  verts[static_cast<std::size_t>(cand[static_cast<std::size_t>(j)])].pos) < merge)
                            buffers.unite(static_cast<int>(i), j);
                }
        }
    }
    UnionFind groups(cand.size());
    for (const auto& sec : sections) {
        auto a = cand_index.find(sec.verts.front()), b = cand_index.find(sec.verts.back());
        if (a == cand_index.end() || b == cand_index.end()) continue;
        if (buffers.find(a->second) == buffers.find(b->second)) groups.unite(a->second, b->second);
    }

    // 5. Road nodes: one per junction group, dead end and boundary vertex.
    RoadNetwork net;
    std::vector<int> node_of(nv, -1);
    std::map<int, int> node_of_group;
    for (std::size_t i = 0; i < cand.size(); ++i) {
        const int g = groups.find(static_cast<int>(i));
        auto it = node_of_group.find(g);
        if (it == node_of_group.end()) {
            it = node_of_group.emplace(g, static_cast<int>(net.nodes.size())).first;
            net.nodes.push_back({RoadNodeKind::junction, {}, {}, {}});
        }
        node_of[static_cast<std::size_t>(cand[i])] = it->second;
        net.nodes[static_cast<std::size_t>(it->second)].osm_nodes.push_back(
            verts[static_cast<std::size_t>(cand[i])].osm);
    }
    // Centre of a group: mean of its junctions (osmnx uses the centroid of the buffer union,
    // which is the same for pairs and within a metre for larger groups).
    for (auto& node : net.nodes) {
        GeoPoint c{};
        for (auto id : node.osm_nodes) {
            const auto& p = verts[static_cast<std::size_t>(vert_of.at(id))].pos;
            c.mx += p.mx;
            c.my += p.my;
            c.px += p.px;
            c.py += p.py;
        }
        const double n = static_cast<double>(node.osm_nodes.size());
        node.pos = {c.mx / n, c.my / n, c.px / n, c.py / n};
    }
    for (std::size_t v = 0; v < nv; ++v) {
        if (!endpoint[v] || node_of[v] >= 0) continue;
        RoadNode k;
        k.kind = verts[v].osm == 0 ? RoadNodeKind::boundary
                                   : (inc[v].size() == 1 ? RoadNodeKind::dead_end : RoadNodeKind::junction);
        k.pos = verts[v].pos;
        if (verts[v].osm != 0) k.osm_nodes.push_back(verts[v].osm);
        node_of[v] = static_cast<int>(net.nodes.size());
        net.nodes.push_back(std::move(k));
    }

    // 6. Roads from sections; sections inside one junction group are the junction itself.
    for (const auto& sec : sections) {
        const int from = node_of[static_cast<std::size_t>(sec.verts.front())];
        const int to = node_of[static_cast<std::size_t>(sec.verts.back())];
        Road r;
        r.from = from;
        r.to = to;
        r.forward = sec.fwd;
        r.backward = sec.bwd;
        const auto& way = data.ways[static_cast<std::size_t>(sec.way)];
        r.osmid = way.id;
        r.highway = way.highway;
        r.name = way.name;
        for (int v : sec.verts) r.line.push_back(verts[static_cast<std::size_t>(v)].pos);
        if (from == to && net.nodes[static_cast<std::size_t>(from)].osm_nodes.size() > 1 && r.length_m() < 2.0 * merge)
            continue;  // a short link between merged junctions
        if (from == to && r.line.size() <= 2) continue;
        // Roads start and end at their node's (consolidated) centre.
        const auto& pf = net.nodes[static_cast<std::size_t>(from)].pos;
        const auto& pt = net.nodes[static_cast<std::size_t>(to)].pos;
        if (mdist(r.line.front(), pf) > 1e-6) r.line.insert(r.line.begin(), pf);
        if (mdist(r.line.back(), pt) > 1e-6) r.line.push_back(pt);
        if (!r.forward && !r.backward) continue;  // contradictory oneway tags
        net.roads.push_back(std::move(r));
    }
    simplify_road_network(net, opt);
    if (net.roads.empty())
        throw Error("no overlap between the OSM roads and the image: no road is left inside the image");
    return net;
}

std::size_t add_destinations(RoadNetwork& net, const GeoFrame& frame, const std::vector<DestinationSpec>& dests,
                             double max_snap_m, double spur_m) {
    const auto& ref = frame.reference();
    std::size_t added = 0;
    for (const auto& d : dests) {
        GeoPoint p;
        if (!frame.lonlat_to_metric(d.lon, d.lat, p.mx, p.my) || !frame.lonlat_to_pixel(d.lon, d.lat, p.px, p.py))
            continue;
        if (p.px < 0 || p.py < 0 || p.px > ref.width - 1 || p.py > ref.height - 1) continue;
        // Nearest point on any road.
        double best = max_snap_m;
        std::size_t br = 0, bi = 0;
        double bt = 0;
        bool found = false;
        for (std::size_t r = 0; r < net.roads.size(); ++r) {
            if (net.roads[r].highway == "destination") continue;  // another destination's spur
            const auto& line = net.roads[r].line;
            for (std::size_t i = 0; i + 1 < line.size(); ++i) {
                const double dx = line[i + 1].mx - line[i].mx, dy = line[i + 1].my - line[i].my;
                const double l2 = dx * dx + dy * dy;
                double t = l2 > 0 ? ((p.mx - line[i].mx) * dx + (p.my - line[i].my) * dy) / l2 : 0.0;
                t = std::clamp(t, 0.0, 1.0);
                const double dd = std::hypot(line[i].mx + t * dx - p.mx, line[i].my + t * dy - p.my);
                if (dd <= best) {
                    best = dd;
                    br = r;
                    bi = i;
                    bt = t;
                    found = true;
                }
            }
        }
        if (!found) continue;
        Road road = net.roads[br];
        const GeoPoint snap = lerp(road.line[bi], road.line[bi + 1], bt);
        // Snapped to (within a metre of) an end of the road: join that node instead of
        // splitting the road into a piece of no length.
        double s_along = 0;
        for (std::size_t i = 0; i < bi; ++i) s_along += mdist(road.line[i], road.line[i + 1]);
        s_along += mdist(road.line[bi], snap);
        int end_node = -1;
        if (s_along < 1.0)
            end_node = road.from;
        else if (road.length_m() - s_along < 1.0)
            end_node = road.to;
        if (end_node >= 0) {
            RoadNode& en = net.nodes[static_cast<std::size_t>(end_node)];
            if (en.kind == RoadNodeKind::dead_end || en.kind == RoadNodeKind::boundary) {
                // A destination at a dead end (or where the road leaves the image) is that end.
                en.kind = RoadNodeKind::destination;
                en.name = d.name;
                ++added;
                continue;
            }
            if (en.kind == RoadNodeKind::destination) continue;  // taken by another destination
        }
        GeoPoint dest = p;
        if (best < 1.0) {
            // On the road: put the destination beside it, to the right of the road direction.
            const double dx = road.line[bi + 1].mx - road.line[bi].mx, dy = road.line[bi + 1].my - road.line[bi].my;
            const double l = std::hypot(dx, dy);
            if (l <= 0) continue;
            dest.mx = snap.mx + spur_m * dy / l;
            dest.my = snap.my - spur_m * dx / l;
            if (!frame.metric_to_pixel(dest.mx, dest.my, dest.px, dest.py)) continue;
            dest.px = std::clamp(dest.px, 0.0, ref.width - 1.0);
            dest.py = std::clamp(dest.py, 0.0, ref.height - 1.0);
        }
        if (end_node >= 0) {
            // Spur from the junction or bend at the road's end.
            const int k = static_cast<int>(net.nodes.size());
            net.nodes.push_back({RoadNodeKind::destination, dest, {}, d.name});
            Road spur;
            spur.from = end_node;
            spur.to = k;
            spur.line = {net.nodes[static_cast<std::size_t>(end_node)].pos, dest};
            spur.name = d.name;
            spur.highway = "destination";
            net.roads.push_back(std::move(spur));
            ++added;
            continue;
        }
        const int j = static_cast<int>(net.nodes.size());
        net.nodes.push_back({RoadNodeKind::junction, snap, {}, {}});
        const int k = static_cast<int>(net.nodes.size());
        net.nodes.push_back({RoadNodeKind::destination, dest, {}, d.name});
        Road a = road, b = road;
        a.line.assign(road.line.begin(), road.line.begin() + static_cast<long>(bi) + 1);
        a.line.push_back(snap);
        a.to = j;
        b.line.assign(road.line.begin() + static_cast<long>(bi) + 1, road.line.end());
        b.line.insert(b.line.begin(), snap);
        b.from = j;
        net.roads[br] = std::move(a);
        net.roads.push_back(std::move(b));
        Road spur;
        spur.from = j;
        spur.to = k;
        spur.line = {snap, dest};
        spur.name = d.name;
        spur.highway = "destination";
        net.roads.push_back(std::move(spur));
        ++added;
    }
    return added;
}

}  // namespace sam::osm
