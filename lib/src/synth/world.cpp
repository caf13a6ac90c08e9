#include "sam/synth/world.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <set>

#include "geom.hpp"
#include "sam/error.hpp"
#include "sam/synth/random.hpp"

namespace sam::synth {

using geom::perp;

double polyline_length(const std::vector<Vec2>& line) {
    double l = 0;
    for (std::size_t i = 0; i + 1 < line.size(); ++i) l += (line[i + 1] - line[i]).norm();
    return l;
}

Vec2 polyline_point(const std::vector<Vec2>& line, double s) {
    if (s <= 0) return line.front();
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
        const double l = (line[i + 1] - line[i]).norm();
        if (s <= l && l > 0) return line[i] + (line[i + 1] - line[i]) * (s / l);
        s -= l;
    }
    return line.back();
}

Vec2 polyline_tangent(const std::vector<Vec2>& line, double s) {
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
        const double l = (line[i + 1] - line[i]).norm();
        if ((s <= l || i + 2 == line.size()) && l > 0) return (line[i + 1] - line[i]) / l;
        s -= l;
    }
    return {1, 0};
}

std::vector<int> junction_degrees(const World& world) {
    std::vector<int> deg(world.junctions.size(), 0);
    for (const auto& c : world.corridors) {
        ++deg[static_cast<std::size_t>(c.a)];
        ++deg[static_cast<std::size_t>(c.b)];
    }
    return deg;
}

Vec2 arm_direction(const World& world, int corridor, int junction) {
    const Corridor& c = world.corridors[static_cast<std::size_t>(corridor)];
    if (c.a == junction) return polyline_tangent(c.line, 0.0);
    return -polyline_tangent(c.line, polyline_length(c.line));
}

namespace {

constexpr double pi = std::numbers::pi;

// Union-find for random spanning trees.
struct Dsu {
    std::vector<int> p;
    explicit Dsu(int n) : p(static_cast<std::size_t>(n)) { std::iota(p.begin(), p.end(), 0); }
    int find(int x) { return p[static_cast<std::size_t>(x)] == x ? x : p[static_cast<std::size_t>(x)] = find(p[static_cast<std::size_t>(x)]); }
    bool unite(int a, int b) {
        a = find(a); b = find(b);
        if (a == b) return false;
        p[static_cast<std::size_t>(a)] = b;
        return true;
    }
};

struct LatticeEdge {
    int a, b;
};

// Joins corridors through degree-2 junctions whose bend is gentle (< 45 degrees): such a
// junction is no changepoint, the corridor simply goes on. Removes unused junctions.
void merge_pass_through(World& w) {
    for (bool changed = true; changed;) {
        changed = false;
        const auto deg = junction_degrees(w);
        for (std::size_t j = 0; j < w.junctions.size() && !changed; ++j) {
            if (deg[j] != 2) continue;
            int c1 = -1, c2 = -1;
            for (std::size_t c = 0; c < w.corridors.size(); ++c) {
                const auto& cc = w.corridors[c];
                if (cc.a == static_cast<int>(j) || cc.b == static_cast<int>(j)) (c1 < 0 ? c1 : c2) = static_cast<int>(c);
            }
            if (c1 < 0 || c2 < 0 || c1 == c2) continue;
            const Vec2 u1 = arm_direction(w, c1, static_cast<int>(j));
            const Vec2 u2 = arm_direction(w, c2, static_cast<int>(j));
            const double bend = pi - std::acos(std::clamp(u1.dot(u2), -1.0, 1.0));
            if (bend >= pi / 4) continue;
            Corridor a = w.corridors[static_cast<std::size_t>(c1)];
            Corridor b = w.corridors[static_cast<std::size_t>(c2)];
            // Orient a to end at j and b to start at j.
            if (a.a == static_cast<int>(j)) { std::reverse(a.line.begin(), a.line.end()); std::swap(a.a, a.b); }
            if (b.b == static_cast<int>(j)) { std::reverse(b.line.begin(), b.line.end()); std::swap(b.a, b.b); }
            if (a.a == b.b) continue;  // would close a loop on one junction
            Corridor m = a;
            m.line.insert(m.line.end(), b.line.begin() + 1, b.line.end());
            m.b = b.b;
            m.width = std::max(a.width, b.width);
            m.main = a.main || b.main;
            w.corridors[static_cast<std::size_t>(c1)] = m;
            w.corridors.erase(w.corridors.begin() + c2);
            changed = true;
        }
    }
    // Drop junctions no corridor uses, renumbering.
    const auto deg = junction_degrees(w);
    std::vector<int> remap(w.junctions.size(), -1);
    std::vector<Junction> kept;
    for (std::size_t j = 0; j < w.junctions.size(); ++j)
        if (deg[j] > 0) { remap[j] = static_cast<int>(kept.size()); kept.push_back(w.junctions[j]); }
    for (auto& c : w.corridors) { c.a = remap[static_cast<std::size_t>(c.a)]; c.b = remap[static_cast<std::size_t>(c.b)]; }
    w.junctions = std::move(kept);
}

// Largest width among the arms of a junction.
double max_width_at(const World& w, int j) {
    double m = 0;
    for (const auto& c : w.corridors)
        if (c.a == j || c.b == j) m = std::max(m, c.width);
    return m;
}

// Changepoint-site intervals along a corridor, in arclength: ends and doors. Used to keep
// clusters apart. Returns false if the corridor cannot hold its end clusters.
struct Interval { double lo, hi; };

Interval end_interval(const World& w, const std::vector<int>& deg, int c, bool at_b) {
    const Corridor& cc = w.corridors[static_cast<std::size_t>(c)];
    const double len = polyline_length(cc.line);
    const int j = at_b ? cc.b : cc.a;
    double r;
    if (deg[static_cast<std::size_t>(j)] == 1) r = 0.5 * cc.width;
    else r = w.node_k * max_width_at(w, j);
    return at_b ? Interval{len - r, len} : Interval{0, r};
}

double site_gap(const Corridor& c) { return std::max(1.0, 0.6 * c.width); }

// Drops corridors too short for the clusters at their two ends (stubs left by clipping or
// short spurs), merging what becomes pass-through.
void drop_short_corridors(World& w) {
    for (bool changed = true; changed;) {
        changed = false;
        const auto deg = junction_degrees(w);
        for (std::size_t c = 0; c < w.corridors.size(); ++c) {
            const Interval a = end_interval(w, deg, static_cast<int>(c), false);
            const Interval b = end_interval(w, deg, static_cast<int>(c), true);
            if (b.lo - a.hi < site_gap(w.corridors[c]) * 2) {
                w.corridors.erase(w.corridors.begin() + static_cast<long>(c));
                changed = true;
                break;
            }
        }
        if (changed) merge_pass_through(w);
    }
}

bool door_fits(const World& w, const std::vector<int>& deg, int c, double s) {
    const Corridor& cc = w.corridors[static_cast<std::size_t>(c)];
    const double r = w.node_k * cc.width;
    const double g = site_gap(cc);
    const Interval me{s - r, s + r};
    if (me.lo - g < end_interval(w, deg, c, false).hi) return false;
    if (me.hi + g > end_interval(w, deg, c, true).lo) return false;
    for (const auto& d : w.doors) {
        if (d.corridor != c) continue;
        if (std::abs(d.s - s) < 2 * r + g) return false;
    }
    return true;
}

std::string room_label(Rng& rng, RoomKind kind, int floor, int& number) {
    switch (kind) {
    case RoomKind::hall: {
        static const char* names[] = {"HALL", "LOBBY", "ATRIUM", "FOYER", "LOUNGE"};
        return names[rng.integer(0, 4)];
    }
    case RoomKind::stairs: return rng.chance(0.5) ? "STAIRS" : "ST";
    case RoomKind::toilet: return rng.chance(0.5) ? "WC" : "TOILET";
    case RoomKind::store: return rng.chance(0.5) ? "STORE" : "PLANT";
    case RoomKind::office: break;
    }
    ++number;
    const std::string num = std::to_string(floor) + (number < 10 ? "0" : "") + std::to_string(number);
    if (rng.chance(0.2)) {
        static const char* pre[] = {"LAB ", "MR ", "SR ", "OFF "};
        return pre[rng.integer(0, 3)] + num;
    }
    return num;
}

// Tries to place a rectangular room beside corridor segment [p0,p1] on a side.
bool room_clear(const World& w, const std::vector<Vec2>& rect) {
    geom::Box rb;
    rb.add(rect);
    for (const auto& c : w.corridors) {
        geom::Box cb;
        cb.add(c.line);
        if (!rb.overlaps(cb, c.width / 2 + w.wall + 0.1)) continue;
        if (geom::polygon_polyline_distance(rect, c.line) < c.width / 2 + w.wall - 1e-6) return false;
    }
    for (const auto& r : w.rooms) {
        geom::Box ob;
        ob.add(r.poly);
        if (!rb.overlaps(ob, w.wall)) continue;
        if (geom::polygon_distance(rect, r.poly) < w.wall - 1e-6) return false;
    }
    return true;
}

void place_rooms(World& w, Rng& rng, const IndoorOptions& o) {
    const auto deg = junction_degrees(w);
    const int floor = rng.integer(1, 9);
    int number = 0;
    auto add_room = [&](int c, int side, double s0, double s1, double depth, RoomKind kind, bool want_door,
                        double door_w, bool leaf) {
        const Corridor& cc = w.corridors[static_cast<std::size_t>(c)];
        const Vec2 t = polyline_tangent(cc.line, (s0 + s1) / 2);
        const Vec2 n = perp(t) * side;
        const double off = cc.width / 2 + w.wall;
        const Vec2 p0 = polyline_point(cc.line, s0), p1 = polyline_point(cc.line, s1);
        std::vector<Vec2> rect{p0 + n * off, p1 + n * off, p1 + n * (off + depth), p0 + n * (off + depth)};
        geom::make_ccw(rect);
        if (!room_clear(w, rect)) return false;
        Room room;
        room.poly = rect;
        room.centre = (p0 + p1) / 2 + n * (off + depth / 2);
        room.kind = kind;
        room.corridor = c;
        room.side = side;
        room.label = room_label(rng, kind, floor, number);
        if (want_door) {
            const double half = (s1 - s0) / 2;
            double sd = (s0 + s1) / 2 + rng.uniform(-0.3, 0.3) * std::max(0.0, half - door_w / 2 - 0.3);
            if (door_fits(w, deg, c, sd)) {
                Door d;
                d.corridor = c;
                d.s = sd;
                d.side = side;
                d.width = door_w;
                d.room = static_cast<int>(w.rooms.size());
                d.leaf = leaf;
                room.door = static_cast<int>(w.doors.size());
                w.doors.push_back(d);
            }
        }
        w.rooms.push_back(room);
        return true;
    };
    // Straight stretches of corridors where rooms may sit: each polyline segment, minus the
    // junction zones at its ends.
    struct Stretch { int c; double s0, s1; };
    std::vector<Stretch> stretches;
    for (std::size_t c = 0; c < w.corridors.size(); ++c) {
        const Corridor& cc = w.corridors[c];
        double acc = 0;
        for (std::size_t i = 0; i + 1 < cc.line.size(); ++i) {
            const double l = (cc.line[i + 1] - cc.line[i]).norm();
            double s0 = acc, s1 = acc + l;
            const int ja = cc.a, jb = cc.b;
            if (i == 0 && deg[static_cast<std::size_t>(ja)] > 1) s0 += max_width_at(w, ja) / 2 + w.wall;
            else if (i > 0) s0 += 1.0;
            if (i + 2 == cc.line.size() && deg[static_cast<std::size_t>(jb)] > 1) s1 -= max_width_at(w, jb) / 2 + w.wall;
            else if (i + 2 < cc.line.size()) s1 -= 1.0;
            if (s1 - s0 > 3.0) stretches.push_back({static_cast<int>(c), s0, s1});
            acc += l;
        }
    }
    // A hall first, so that it finds room.
    if (rng.chance(o.hall_p) && !stretches.empty()) {
        for (int attempt = 0; attempt < 6; ++attempt) {
            const auto& st = stretches[static_cast<std::size_t>(rng.integer(0, static_cast<int>(stretches.size()) - 1))];
            const double len = std::min(st.s1 - st.s0, rng.uniform(9.0, 20.0));
            if (len < 7.0) continue;
            const double s0 = st.s0 + rng.uniform(0.0, st.s1 - st.s0 - len);
            const int side = rng.chance(0.5) ? 1 : -1;
            if (add_room(st.c, side, s0, s0 + len, rng.uniform(7.0, 14.0), RoomKind::hall, true,
                         std::min(0.6 * len, rng.uniform(3.0, 6.0)), false))
                break;
        }
    }
    for (const auto& st : stretches) {
        for (int side : {1, -1}) {
            if (rng.chance(0.15)) continue;  // a blank wall
            double s = st.s0;
            while (st.s1 - s >= 3.0) {
                const double len = std::min(st.s1 - s, rng.uniform(3.0, 8.0));
                if (len < 3.0) break;
                const double depth = rng.uniform(3.0, 7.0);
                const double kr = rng.uniform();
                const RoomKind kind = kr < 0.78 ? RoomKind::office : kr < 0.86 ? RoomKind::toilet
                                      : kr < 0.93 ? RoomKind::stairs : RoomKind::store;
                const bool door = rng.chance(kind == RoomKind::store ? 0.3 : o.door_p);
                if (add_room(st.c, side, s, s + len, depth, kind, door, rng.uniform(0.9, 1.3), true) ||
                    add_room(st.c, side, s, s + len, 3.0, kind, door, rng.uniform(0.9, 1.3), true))
                    s += len + w.wall;
                else
                    s += 1.0;
            }
        }
    }
}

// Shifts the world so that its geometry's bounding box (plus margin) starts at the origin.
void normalise_extent(World& w, double margin) {
    geom::Box b;
    for (const auto& j : w.junctions) b.add(j.p);
    for (const auto& c : w.corridors) b.add(c.line);
    for (const auto& r : w.rooms) b.add(r.poly);
    b.x0 -= margin; b.y0 -= margin; b.x1 += margin; b.y1 += margin;
    const Vec2 o(b.x0, b.y0);
    for (auto& j : w.junctions) j.p -= o;
    for (auto& c : w.corridors) for (auto& p : c.line) p -= o;
    for (auto& r : w.rooms) { for (auto& p : r.poly) p -= o; r.centre -= o; }
    w.width = b.x1 - b.x0;
    w.height = b.y1 - b.y0;
}

}  // namespace

namespace {

World indoor_attempt(std::uint64_t seed, int attempt, const IndoorOptions& o) {
    Rng rng(Rng::mix(seed, 1 + 1000 * static_cast<std::uint64_t>(attempt)));
    World w;
    w.kind = WorldKind::indoor;
    w.seed = seed;
    w.style = "offices";
    w.wall = rng.uniform(0.15, 0.3);
    w.node_k = rng.uniform(0.75, 1.0);

    const int nx = rng.integer(o.min_grid, o.max_grid);
    int ny = rng.integer(1, std::max(1, std::min(3, o.max_grid - 1)));
    if (nx * ny < 4) ny = 2;  // at least a few junctions
    std::vector<double> xs{0}, ys{0};
    for (int i = 1; i < nx; ++i) {
        double s = rng.uniform(o.min_spacing, o.max_spacing);
        if (rng.chance(0.2)) s *= 1.6;  // a long, sparse corridor
        xs.push_back(xs.back() + s);
    }
    for (int j = 1; j < ny; ++j) ys.push_back(ys.back() + rng.uniform(o.min_spacing, o.max_spacing * 0.8));
    const int n = nx * ny;
    std::vector<Vec2> pts(static_cast<std::size_t>(n));
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const double jit = 0.035 * o.min_spacing;
            pts[static_cast<std::size_t>(j * nx + i)] = Vec2(xs[static_cast<std::size_t>(i)] + rng.uniform(-jit, jit),
                                                              ys[static_cast<std::size_t>(j)] + rng.uniform(-jit, jit));
        }
    std::vector<LatticeEdge> cand;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            if (i + 1 < nx) cand.push_back({j * nx + i, j * nx + i + 1});
            if (j + 1 < ny) cand.push_back({j * nx + i, (j + 1) * nx + i});
        }
    rng.shuffle(cand);
    Dsu dsu(n);
    std::vector<LatticeEdge> tree, rest;
    for (const auto& e : cand) (dsu.unite(e.a, e.b) ? tree : rest).push_back(e);
    // Prune leaves so that floors vary in size, then add loops among what is left.
    std::vector<bool> alive(static_cast<std::size_t>(n), true);
    int target = rng.integer(std::max(4, (2 * n) / 3), n);
    for (int count = n; count > target;) {
        std::vector<int> deg(static_cast<std::size_t>(n), 0);
        for (const auto& e : tree) { ++deg[static_cast<std::size_t>(e.a)]; ++deg[static_cast<std::size_t>(e.b)]; }
        std::vector<int> leaves;
        for (int v = 0; v < n; ++v) if (alive[static_cast<std::size_t>(v)] && deg[static_cast<std::size_t>(v)] == 1) leaves.push_back(v);
        if (leaves.size() <= 2 && count <= 3) break;
        if (leaves.empty()) break;
        const int v = leaves[static_cast<std::size_t>(rng.integer(0, static_cast<int>(leaves.size()) - 1))];
        alive[static_cast<std::size_t>(v)] = false;
        std::erase_if(tree, [&](const LatticeEdge& e) { return e.a == v || e.b == v; });
        --count;
    }
    for (const auto& e : rest)
        if (alive[static_cast<std::size_t>(e.a)] && alive[static_cast<std::size_t>(e.b)] && rng.chance(o.extra_edge_p)) tree.push_back(e);

    for (const auto& p : pts) w.junctions.push_back({p, false});
    auto add_corridor = [&](int a, int b) {
        Corridor c;
        c.a = a;
        c.b = b;
        c.line = {w.junctions[static_cast<std::size_t>(a)].p, w.junctions[static_cast<std::size_t>(b)].p};
        c.width = rng.uniform(o.min_width, o.max_width);
        if (rng.chance(0.25)) { c.width = std::min(4.0, c.width * 1.3); c.main = true; }
        w.corridors.push_back(c);
    };
    for (const auto& e : tree) add_corridor(e.a, e.b);
    // Spurs: short dead ends or exits in lattice directions that are still free.
    {
        std::vector<std::set<int>> used(static_cast<std::size_t>(n));  // directions 0 E, 1 N, 2 W, 3 S
        for (const auto& e : tree) {
            const int d = (e.b - e.a == 1) ? 0 : 1;
            used[static_cast<std::size_t>(e.a)].insert(d);
            used[static_cast<std::size_t>(e.b)].insert(d + 2);
        }
        // A new corridor piece must keep clear of every corridor it does not start from.
        auto spur_clear = [&](const Vec2& a, const Vec2& b) {
            for (const auto& c : w.corridors)
                for (std::size_t i = 0; i + 1 < c.line.size(); ++i)
                    if (geom::segment_distance(a, b, c.line[i], c.line[i + 1]) < c.width / 2 + o.max_width + 2.0) return false;
            return true;
        };
        for (int v = 0; v < n; ++v) {
            if (!alive[static_cast<std::size_t>(v)] || used[static_cast<std::size_t>(v)].empty()) continue;
            for (int d = 0; d < 4; ++d) {
                if (used[static_cast<std::size_t>(v)].count(d) || !rng.chance(0.3)) continue;
                const int i = v % nx, j = v / nx;
                const bool outward = (d == 0 && i == nx - 1) || (d == 2 && i == 0) || (d == 1 && j == ny - 1) || (d == 3 && j == 0);
                double len;
                if (outward) len = rng.uniform(5.0, 12.0);
                else {
                    const double sp = (d % 2 == 0) ? (d == 0 ? xs[static_cast<std::size_t>(i + 1)] - xs[static_cast<std::size_t>(i)]
                                                             : xs[static_cast<std::size_t>(i)] - xs[static_cast<std::size_t>(i - 1)])
                                                   : (d == 1 ? ys[static_cast<std::size_t>(j + 1)] - ys[static_cast<std::size_t>(j)]
                                                             : ys[static_cast<std::size_t>(j)] - ys[static_cast<std::size_t>(j - 1)]);
                    const double neighbour = static_cast<double>(alive[static_cast<std::size_t>(
                        d == 0 ? v + 1 : d == 2 ? v - 1 : d == 1 ? v + nx : v - nx)]);
                    // Leave room for the neighbour's own spur and both corridors' widths.
                    len = rng.uniform(4.0, std::max(4.1, sp * (neighbour > 0 ? 0.4 : 0.6) - 3.0));
                    if (sp * 0.4 - 3.0 < 4.0) continue;
                }
                static const double dx[] = {1, 0, -1, 0}, dy[] = {0, 1, 0, -1};
                Vec2 dir(dx[d], dy[d]);
                // Outward wings are sometimes diagonal and end in a cross-bar, as many
                // buildings (and the reference sketches) have.
                const bool wing = outward && rng.chance(0.35);
                if (wing) {
                    dir = geom::rotate(dir, (rng.chance(0.5) ? 1 : -1) * pi / 4);
                    len = rng.uniform(9.0, 22.0);
                }
                const Vec2 start = w.junctions[static_cast<std::size_t>(v)].p;
                const Vec2 p = start + dir * len;
                if (!spur_clear(start + dir * 4.0, p + dir * 4.0)) continue;
                w.junctions.push_back({p, outward && rng.chance(0.5 + o.exit_p / 2)});
                add_corridor(v, static_cast<int>(w.junctions.size()) - 1);
                used[static_cast<std::size_t>(v)].insert(d);
                if (wing && rng.chance(0.6)) {
                    const int jw = static_cast<int>(w.junctions.size()) - 1;
                    w.junctions[static_cast<std::size_t>(jw)].exit = false;
                    for (double sgn : {1.0, -1.0}) {
                        if (sgn < 0 && rng.chance(0.3)) continue;
                        const Vec2 arm = geom::perp(dir) * sgn;
                        const double al = rng.uniform(5.0, 10.0);
                        if (!spur_clear(p + arm * 3.0, p + arm * (al + 3.0))) continue;
                        w.junctions.push_back({p + arm * al, rng.chance(o.exit_p + 0.2)});
                        add_corridor(jw, static_cast<int>(w.junctions.size()) - 1);
                    }
                }
            }
        }
    }
    merge_pass_through(w);
    drop_short_corridors(w);
    const auto deg = junction_degrees(w);
    for (std::size_t j = 0; j < w.junctions.size(); ++j)
        if (deg[j] == 1 && !w.junctions[j].exit) w.junctions[j].exit = rng.chance(o.exit_p * 0.5);
    place_rooms(w, rng, o);
    normalise_extent(w, 3.0);
    return w;
}

}  // namespace

World generate_indoor(std::uint64_t seed, const IndoorOptions& o) {
    // Floors with fewer than two real junctions, or without a dead end or exit (so without a
    // destination on the corridors), teach little: draw again (deterministically).
    for (int attempt = 0;; ++attempt) {
        World w = indoor_attempt(seed, attempt, o);
        const auto deg = junction_degrees(w);
        const auto junctions = std::count_if(deg.begin(), deg.end(), [](int d) { return d >= 3; });
        const auto ends = std::count_if(deg.begin(), deg.end(), [](int d) { return d == 1; });
        if ((junctions >= 2 && ends >= 1) || attempt >= 20) return w;
    }
}

// ---------------------------------------------------------------------------------------
// Outdoor

namespace {

bool in_water(const World& w, const Vec2& p, double buffer) {
    for (const auto& poly : w.water) {
        if (geom::point_in_polygon(p, poly)) return true;
        if (buffer > 0) {
            for (std::size_t i = 0; i < poly.size(); ++i)
                if (geom::point_segment_distance(p, poly[i], poly[(i + 1) % poly.size()]) < buffer) return true;
        }
    }
    return false;
}

// Splits a polyline at arclength s into [0, s] and [s, L].
std::pair<std::vector<Vec2>, std::vector<Vec2>> split_polyline(const std::vector<Vec2>& line, double s) {
    std::vector<Vec2> a{line.front()}, b;
    double acc = 0;
    std::size_t i = 0;
    for (; i + 1 < line.size(); ++i) {
        const double l = (line[i + 1] - line[i]).norm();
        if (acc + l >= s) break;
        acc += l;
        a.push_back(line[i + 1]);
    }
    const Vec2 p = polyline_point(line, s);
    a.push_back(p);
    b.push_back(p);
    for (std::size_t k = i + 1; k < line.size(); ++k) b.push_back(line[k]);
    auto dedupe = [](std::vector<Vec2>& v) {
        std::vector<Vec2> out;
        for (const auto& q : v) if (out.empty() || (q - out.back()).norm() > 1e-6) out.push_back(q);
        if (out.size() < 2) out = {v.front(), v.back()};
        v = out;
    };
    dedupe(a);
    dedupe(b);
    return {a, b};
}

// Does a world-space polyline keep clear (distance >= d) of every corridor except skip?
bool clear_of_roads(const World& w, const std::vector<Vec2>& line, double d, int skip_a, int skip_b) {
    for (std::size_t c = 0; c < w.corridors.size(); ++c) {
        if (static_cast<int>(c) == skip_a || static_cast<int>(c) == skip_b) continue;
        const auto& cc = w.corridors[c];
        for (std::size_t i = 0; i + 1 < line.size(); ++i)
            for (std::size_t k = 0; k + 1 < cc.line.size(); ++k)
                if (geom::segment_distance(line[i], line[i + 1], cc.line[k], cc.line[k + 1]) < d + cc.width / 2) return false;
    }
    return true;
}

}  // namespace

World generate_outdoor(std::uint64_t seed, const OutdoorOptions& o) {
    Rng rng(Rng::mix(seed, 2));
    World w;
    w.kind = WorldKind::outdoor;
    w.seed = seed;
    const double sr = rng.uniform();
    w.style = sr < 0.4 ? "grid" : sr < 0.75 ? "industrial" : "curved";
    w.node_k = rng.uniform(1.2, 1.7);
    const double ext = rng.uniform(o.min_extent, o.max_extent);
    w.width = ext;
    w.height = ext * rng.uniform(0.65, 1.0);
    if (rng.chance(0.5)) std::swap(w.width, w.height);
    const double angle = rng.uniform(0.0, pi / 2);
    const bool industrial = w.style == "industrial";
    const bool curved = w.style == "curved";
    const double base_x = rng.uniform(o.min_block, o.max_block);
    const double base_y = rng.uniform(o.min_block, o.max_block) * (industrial ? 1.3 : 1.0);
    const double jitter = industrial ? 0.1 : curved ? 0.05 : 0.03;

    // Water first: a wavy coast along one border.
    if (rng.chance(o.water_p)) {
        const int side = rng.integer(0, 3);
        const double depth = rng.uniform(0.12, 0.3) * ((side % 2 == 0) ? w.width : w.height);
        std::vector<Vec2> poly;
        const int m = 40;
        const double a1 = rng.uniform(0.02, 0.06) * ext, f1 = rng.uniform(1.0, 3.0), p1 = rng.uniform(0, 2 * pi);
        const double a2 = rng.uniform(0.0, 0.02) * ext, f2 = rng.uniform(4.0, 8.0), p2 = rng.uniform(0, 2 * pi);
        for (int i = 0; i <= m; ++i) {
            const double t = static_cast<double>(i) / m;
            const double off = depth + a1 * std::sin(2 * pi * f1 * t + p1) + a2 * std::sin(2 * pi * f2 * t + p2);
            switch (side) {
            case 0: poly.emplace_back(off, t * w.height); break;                 // west
            case 1: poly.emplace_back(t * w.width, w.height - off); break;       // north
            case 2: poly.emplace_back(w.width - off, w.height * (1 - t)); break; // east
            default: poly.emplace_back(w.width * (1 - t), off); break;           // south
            }
        }
        const double big = 50.0;
        switch (side) {
        case 0: poly.emplace_back(-big, w.height + big); poly.emplace_back(-big, -big); break;
        case 1: poly.emplace_back(w.width + big, w.height + big); poly.emplace_back(-big, w.height + big); break;
        case 2: poly.emplace_back(w.width + big, -big); poly.emplace_back(w.width + big, w.height + big); break;
        default: poly.emplace_back(-big, -big); poly.emplace_back(w.width + big, -big); break;
        }
        geom::make_ccw(poly);
        w.water.push_back(poly);
    }

    // Lattice over the rotated extent.
    const Vec2 centre(w.width / 2, w.height / 2);
    const double radius = std::hypot(w.width, w.height) / 2 + std::max(base_x, base_y);
    std::vector<double> xs, ys;
    for (double x = -rng.uniform(0, base_x); x > -radius; x -= base_x * (industrial ? rng.uniform(0.7, 1.4) : 1.0)) xs.insert(xs.begin(), x);
    for (double x = xs.back() + base_x; x < radius; x += base_x * (industrial ? rng.uniform(0.7, 1.4) : 1.0)) xs.push_back(x);
    for (double y = -rng.uniform(0, base_y); y > -radius; y -= base_y * (industrial ? rng.uniform(0.7, 1.4) : 1.0)) ys.insert(ys.begin(), y);
    for (double y = ys.back() + base_y; y < radius; y += base_y * (industrial ? rng.uniform(0.7, 1.4) : 1.0)) ys.push_back(y);
    const int nx = static_cast<int>(xs.size()), ny = static_cast<int>(ys.size());
    std::vector<Vec2> pts;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const Vec2 q(xs[static_cast<std::size_t>(i)] + rng.uniform(-jitter, jitter) * base_x,
                         ys[static_cast<std::size_t>(j)] + rng.uniform(-jitter, jitter) * base_y);
            pts.push_back(centre + geom::rotate(q, angle));
        }
    const double remove_p = industrial ? 0.3 : curved ? 0.15 : 0.08;
    const double road_w = rng.uniform(o.min_width, o.max_width);
    struct Raw { int a, b; std::vector<Vec2> line; double width; bool main; };
    std::vector<Raw> raw;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            for (int d = 0; d < 2; ++d) {
                const int a = j * nx + i;
                const int b = d == 0 ? (i + 1 < nx ? a + 1 : -1) : (j + 1 < ny ? a + nx : -1);
                if (b < 0 || rng.chance(remove_p)) continue;
                Raw r{a, b, {}, road_w * rng.uniform(0.8, 1.1), false};
                // Arterial rows/columns are wider.
                if ((d == 0 && j % 3 == 1) || (d == 1 && i % 3 == 1)) { r.width = std::min(o.max_width * 1.3, r.width * 1.35); r.main = true; }
                const Vec2 pa = pts[static_cast<std::size_t>(a)], pb = pts[static_cast<std::size_t>(b)];
                if (curved && rng.chance(0.7)) {
                    const Vec2 ctrl = (pa + pb) / 2 + perp((pb - pa).normalized()) * ((pb - pa).norm() * rng.uniform(-0.1, 0.1));
                    for (int k = 0; k <= 12; ++k) {
                        const double t = k / 12.0;
                        r.line.push_back((1 - t) * (1 - t) * pa + 2 * (1 - t) * t * ctrl + t * t * pb);
                    }
                } else {
                    r.line = {pa, pb};
                }
                raw.push_back(std::move(r));
            }
        }
    // Remove roads that touch water (with a buffer); clip the rest to the map.
    const double water_buffer = 8.0;
    std::map<int, int> lattice_to_junction;
    auto junction_of = [&](int lattice) {
        auto it = lattice_to_junction.find(lattice);
        if (it != lattice_to_junction.end()) return it->second;
        w.junctions.push_back({pts[static_cast<std::size_t>(lattice)], false});
        return lattice_to_junction[lattice] = static_cast<int>(w.junctions.size()) - 1;
    };
    auto inside = [&](const Vec2& p) { return p.x() >= 0 && p.y() >= 0 && p.x() <= w.width && p.y() <= w.height; };
    for (const auto& r : raw) {
        // Densify straight lines so that clipping and water tests are exact enough.
        std::vector<Vec2> line;
        for (std::size_t i = 0; i + 1 < r.line.size(); ++i) {
            const int k = std::max(1, static_cast<int>((r.line[i + 1] - r.line[i]).norm() / 10.0));
            for (int q = 0; q < k; ++q) line.push_back(r.line[i] + (r.line[i + 1] - r.line[i]) * (static_cast<double>(q) / k));
        }
        line.push_back(r.line.back());
        bool wet = false;
        for (const auto& p : line) if (in_water(w, p, water_buffer + r.width / 2)) { wet = true; break; }
        if (wet) continue;
        // Inside runs.
        std::vector<Vec2> run;
        int run_start = -1;  // lattice id or -1 = border
        auto flush = [&](int end_lattice) {
            if (run.size() >= 2 && polyline_length(run) > 25.0) {
                Corridor c;
                c.a = run_start >= 0 ? junction_of(run_start) : (w.junctions.push_back({run.front(), true}), static_cast<int>(w.junctions.size()) - 1);
                c.b = end_lattice >= 0 ? junction_of(end_lattice) : (w.junctions.push_back({run.back(), true}), static_cast<int>(w.junctions.size()) - 1);
                // Simplify straight densified runs back to their ends.
                c.line = run;
                if (r.line.size() == 2) c.line = {run.front(), run.back()};
                c.width = r.width;
                c.main = r.main;
                w.corridors.push_back(c);
            }
            run.clear();
        };
        for (std::size_t i = 0; i < line.size(); ++i) {
            const bool in = inside(line[i]);
            if (i > 0 && in != inside(line[i - 1])) {
                // Crossing the border: find the crossing point by bisection.
                Vec2 lo = line[i - 1], hi = line[i];
                for (int it = 0; it < 40; ++it) {
                    const Vec2 mid = (lo + hi) / 2;
                    (inside(mid) == inside(line[i - 1]) ? lo : hi) = mid;
                }
                const Vec2 x = inside(line[i - 1]) ? lo : hi;
                if (in) { run = {x}; run_start = -1; }
                else { run.push_back(x); flush(-1); }
            }
            if (in) {
                if (run.empty()) { run_start = (i == 0) ? r.a : -1; }
                if (run.empty() || (line[i] - run.back()).norm() > 1e-6) run.push_back(line[i]);
            }
        }
        if (!run.empty()) flush(inside(line.back()) ? r.b : -1);
    }
    // Dead-end spurs off the middle of roads, into the plots.
    const double spur_p = industrial ? 0.35 : 0.15;
    const std::size_t n_roads = w.corridors.size();
    for (std::size_t c = 0; c < n_roads; ++c) {
        if (!rng.chance(spur_p)) continue;
        const Corridor cc = w.corridors[c];
        const double len = polyline_length(cc.line);
        if (len < 90) continue;
        const double s = len * rng.uniform(0.35, 0.65);
        const Vec2 p = polyline_point(cc.line, s);
        const Vec2 n = perp(polyline_tangent(cc.line, s)) * (rng.chance(0.5) ? 1.0 : -1.0);
        const double spur_len = rng.uniform(35.0, std::max(36.0, 0.45 * std::min(base_x, base_y)));
        const Vec2 e = p + n * spur_len;
        if (!inside(e) || in_water(w, e, water_buffer + cc.width)) continue;
        const Vec2 start = p + n * (cc.width / 2 + 1.0);
        if (!clear_of_roads(w, {start, e + n * 5.0}, 15.0, static_cast<int>(c), -1)) continue;
        auto [l1, l2] = split_polyline(cc.line, s);
        w.junctions.push_back({p, false});
        const int jm = static_cast<int>(w.junctions.size()) - 1;
        w.junctions.push_back({e, false});
        const int je = jm + 1;
        Corridor c1 = cc, c2 = cc, c3 = cc;
        c1.line = l1; c1.b = jm;
        c2.line = l2; c2.a = jm;
        c3.line = {p, e}; c3.a = jm; c3.b = je; c3.width = cc.width * rng.uniform(0.6, 0.85); c3.main = false;
        w.corridors[c] = c1;
        w.corridors.push_back(c2);
        w.corridors.push_back(c3);
    }
    merge_pass_through(w);
    drop_short_corridors(w);
    // Junctions of degree 1 that are not on the border are dead ends.
    {
        const auto deg = junction_degrees(w);
        for (std::size_t j = 0; j < w.junctions.size(); ++j)
            if (deg[j] == 1) {
                const Vec2& p = w.junctions[j].p;
                w.junctions[j].exit = p.x() < 0.5 || p.y() < 0.5 || p.x() > w.width - 0.5 || p.y() > w.height - 0.5;
            }
    }

    // Buildings: rectangles aligned with the lattice, set back from roads, off the water.
    auto building_ok = [&](const std::vector<Vec2>& poly, double setback) {
        geom::Box bb;
        bb.add(poly);
        if (bb.x0 < -20 || bb.y0 < -20 || bb.x1 > w.width + 20 || bb.y1 > w.height + 20) return false;
        for (const auto& p : poly) if (in_water(w, p, 3.0)) return false;
        for (const auto& c : w.corridors) {
            geom::Box cb;
            cb.add(c.line);
            if (!bb.overlaps(cb, c.width / 2 + setback)) continue;
            if (geom::polygon_polyline_distance(poly, c.line) < c.width / 2 + setback) return false;
        }
        for (const auto& b : w.buildings) {
            geom::Box ob;
            ob.add(b.poly);
            if (!bb.overlaps(ob, 3.0)) continue;
            if (geom::polygon_distance(poly, b.poly) < 3.0) return false;
        }
        return true;
    };
    const Vec2 ux = geom::rotate(Vec2(1, 0), angle);
    // Tall occluders first, in a corner beside a junction, leaning over it.
    {
        const auto deg = junction_degrees(w);
        std::vector<int> cands;
        for (std::size_t j = 0; j < w.junctions.size(); ++j) if (deg[j] >= 3) cands.push_back(static_cast<int>(j));
        rng.shuffle(cands);
        const int want = rng.integer(0, o.max_occluders);
        int placed = 0;
        for (int j : cands) {
            if (placed >= want) break;
            const Vec2 jp = w.junctions[static_cast<std::size_t>(j)].p;
            const double q = (rng.integer(0, 3) + 0.5) * pi / 2 + angle;
            const Vec2 dir(std::cos(q), std::sin(q));
            const double half = rng.uniform(12.0, 22.0);
            for (double d = road_w + half; d < 3 * (road_w + half) + 20; d += 3.0) {
                const Vec2 c = jp + dir * d;
                auto poly = geom::oriented_rect(c, ux, half, half * rng.uniform(0.7, 1.0));
                if (!building_ok(poly, 4.0)) continue;
                Building b;
                b.poly = poly;
                b.height = rng.uniform(45.0, 90.0);
                b.roof = rng.integer(0, 5);
                b.occluder = true;
                b.lean = -dir * (d - rng.uniform(0.0, 0.3) * road_w);
                w.buildings.push_back(b);
                ++placed;
                break;
            }
        }
    }
    const int tries = static_cast<int>(w.width * w.height / 250.0);
    for (int t = 0; t < tries; ++t) {
        const Vec2 c(rng.uniform(0, w.width), rng.uniform(0, w.height));
        const Vec2 u = rng.chance(0.5) ? ux : perp(ux);
        // Many small sheds and a few large halls.
        const bool large = rng.chance(0.25);
        const double hu = large ? rng.uniform(20.0, industrial ? 50.0 : 30.0) : rng.uniform(5.0, 16.0);
        const double hv = large ? rng.uniform(12.0, industrial ? 30.0 : 20.0) : rng.uniform(4.0, 10.0);
        auto poly = geom::oriented_rect(c, u, hu, hv);
        if (!building_ok(poly, rng.uniform(3.0, 9.0))) continue;
        Building b;
        b.poly = poly;
        b.height = rng.uniform(4.0, industrial ? 18.0 : 30.0);
        b.roof = rng.weighted({0.35, 0.3, 0.12, 0.08, 0.1, 0.05});
        w.buildings.push_back(b);
    }
    // Trees along some roads and in clumps.
    for (const auto& c : w.corridors) {
        if (!rng.chance(0.4)) continue;
        const double len = polyline_length(c.line);
        const double side = rng.chance(0.5) ? 1.0 : -1.0;
        for (double s = rng.uniform(5, 15); s < len - 5; s += rng.uniform(8, 16)) {
            const Vec2 p = polyline_point(c.line, s) + perp(polyline_tangent(c.line, s)) * side * (c.width / 2 + rng.uniform(3.0, 6.0));
            w.trees.push_back({p, rng.uniform(2.0, 4.5)});
        }
    }
    const int clumps = rng.integer(2, 8);
    for (int k = 0; k < clumps; ++k) {
        const Vec2 c(rng.uniform(0, w.width), rng.uniform(0, w.height));
        const int m = rng.integer(5, 25);
        for (int i = 0; i < m; ++i) w.trees.push_back({c + Vec2(rng.normal(0, 15), rng.normal(0, 15)), rng.uniform(2.5, 5.0)});
    }
    // Keep only trees off roads, buildings and water.
    std::erase_if(w.trees, [&](const Tree& t) {
        if (in_water(w, t.p, 0)) return true;
        for (const auto& c : w.corridors)
            for (std::size_t i = 0; i + 1 < c.line.size(); ++i)
                if (geom::point_segment_distance(t.p, c.line[i], c.line[i + 1]) < c.width / 2 + t.radius * 0.5) return true;
        for (const auto& b : w.buildings) if (geom::point_in_polygon(t.p, b.poly)) return true;
        return false;
    });
    return w;
}

}  // namespace sam::synth
