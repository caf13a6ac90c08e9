// Road network -> SAM in the reference pattern (docs/osm.md).
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "sam/graph/geometry.hpp"
#include "sam/osm/osm.hpp"

namespace sam::osm {
namespace {

double mdist(const GeoPoint& a, const GeoPoint& b) {
    return std::hypot(a.mx - b.mx, a.my - b.my);
}

GeoPoint point_at(const std::vector<GeoPoint>& line, double s) {
    if (s <= 0) return line.front();
    for (std::size_t i = 1; i < line.size(); ++i) {
        const double d = mdist(line[i - 1], line[i]);
        if (s <= d && d > 0) {
            const double t = s / d;
            const auto& a = line[i - 1];
            const auto& b = line[i];
            return {a.mx + t * (b.mx - a.mx), a.my + t * (b.my - a.my), a.px + t * (b.px - a.px),
                    a.py + t * (b.py - a.py)};
        }
        s -= d;
    }
    return line.back();
}

// Heading slot of a travel direction (dx, dy) in image pixels (y down): slot 0 points down
// the image (south in a north-up map), slot 1 up; the reference annotations do the same
// for ~95% of their go-forward edges (docs/osm.md).
int slot_of(double dx, double dy) {
    if (dy > 1e-9) return 0;
    if (dy < -1e-9) return 1;
    return dx > 0 ? 0 : 1;
}

bool is_cluster(RoadNodeKind k) {
    return k == RoadNodeKind::junction || k == RoadNodeKind::bend;
}

struct Arm {
    std::size_t road;
    bool at_from;       // the arm is the road's from end
    NodeId sam_node{};  // arm changepoint (clusters) or the node itself
    GeoPoint pos;
    double along = 0.0;  // arc length of pos from the road's from end, metres
    bool arrive = true;  // travel along the road towards the cluster allowed
    bool leave = true;   // travel away from the cluster allowed
};

// Behaviours for the exits of one heading: by the turn threshold, and where two exits would
// share a behaviour, the order-preserving assignment closest to the ideal angles
// (left +90, forward 0, right -90). Returns behaviour per exit, -1 = dropped.
std::vector<int> assign_behaviours(const std::vector<double>& turns, double threshold, const BehaviourSet& set,
                                   bool& conflict) {
    const int left = set.index_of("turn-left"), fwd = set.index_of("go-forward"), right = set.index_of("turn-right");
    std::vector<int> out(turns.size(), -1);
    std::vector<int> seen(set.size(), 0);
    bool clash = false;
    for (std::size_t i = 0; i < turns.size(); ++i) {
        out[i] = behaviour_from_turn(set, turns[i], threshold);
        if (seen[static_cast<std::size_t>(out[i])]++) clash = true;
    }
    conflict = clash;
    if (!clash) return out;
    // Exits ordered most-left first; behaviours ordered left, forward, right.
    std::vector<std::size_t> order(turns.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return turns[a] > turns[b]; });
    const int beh[3] = {left, fwd, right};
    const double ideal[3] = {90.0, 0.0, -90.0};
    double best = std::numeric_limits<double>::infinity();
    std::vector<int> best_assign;
    const std::size_t n = order.size();
    // Each exit gets one of the 3 behaviours or none; assigned ones strictly increase.
    std::vector<int> a(n, -1);
    std::function<void(std::size_t, int, double)> rec = [&](std::size_t i, int last, double cost) {
        if (i == n) {
            // Dropping an exit costs more than any angle mismatch, so as many as possible stay.
            if (cost < best) {
                best = cost;
                best_assign = a;
            }
            return;
        }
        a[i] = -1;
        rec(i + 1, last, cost + 1000.0);
        for (int b = last + 1; b < 3; ++b) {
            a[i] = b;
            rec(i + 1, b, cost + std::abs(turns[order[i]] - ideal[b]));
        }
        a[i] = -1;
    };
    rec(0, -1, 0.0);
    for (std::size_t i = 0; i < n; ++i) out[order[i]] = best_assign[i] < 0 ? -1 : beh[best_assign[i]];
    return out;
}

// frame == nullptr: an image without georeference (road networks read from a mask); the
// metric coordinates are then pixels and the nodes get no geo_x/geo_y.
Sam build_sam_impl(const RoadNetwork& net, const GeoFrame* frame, const SamBuildOptions& opt, SamBuildStats* stats) {
    SamBuildStats st;
    Sam sam(BehaviourSet::decision());
    const BehaviourSet& set = sam.behaviours();
    const int fwd = set.index_of("go-forward");
    auto& gp = sam.props();
    gp.map_type = "satellite";
    if (frame) {
        const auto& ref = frame->reference();
        gp.image_width = ref.width;
        gp.image_height = ref.height;
        gp.crs = ref.crs;
        gp.geotransform = ref.geotransform;
    }

    auto add = [&](NodeKind kind, const GeoPoint& p, const std::string& role, std::size_t key) {
        NodeProps np;
        np.kind = kind;
        np.x = p.px;
        np.y = p.py;
        if (frame) {
            double gx = 0, gy = 0;
            frame->pixel_to_crs(p.px, p.py, gx, gy);
            np.geo_x = gx;
            np.geo_y = gy;
        }
        np.extra["osm_role"] = role;
        np.extra["osm_key"] = std::to_string(key);
        return sam.add_node(std::move(np));
    };

    // Single nodes (dead ends, boundary, destinations) come first so their ids are stable.
    std::vector<std::optional<NodeId>> single(net.nodes.size());
    std::vector<std::vector<Arm>> arms(net.nodes.size());
    for (std::size_t r = 0; r < net.roads.size(); ++r) {
        const Road& road = net.roads[r];
        st.oneway_roads += !(road.forward && road.backward);
        arms[static_cast<std::size_t>(road.from)].push_back({r, true, {}, {}, 0.0, road.backward, road.forward});
        arms[static_cast<std::size_t>(road.to)].push_back(
            {r, false, {}, {}, road.length_m(), road.forward, road.backward});
    }
    for (std::size_t k = 0; k < net.nodes.size(); ++k) {
        const auto& n = net.nodes[k];
        if (is_cluster(n.kind)) {
            (n.kind == RoadNodeKind::junction ? st.junctions : st.bends)++;
            for (auto& arm : arms[k]) {
                const Road& road = net.roads[arm.road];
                const double len = road.length_m();
                const double offset = n.arm_offset_m > 0 ? n.arm_offset_m : opt.arm_offset_m;
                const double s = std::min(offset, opt.arm_fraction * len);
                arm.along = arm.at_from ? s : len - s;
                arm.pos = point_at(road.line, arm.along);
                arm.sam_node = add(NodeKind::changepoint, arm.pos, std::string(to_string(n.kind)) + "-arm", k);
            }
            continue;
        }
        // One road end expected; the node's out-degree decides its kind (destinations have 1).
        std::size_t out = 0;
        for (const auto& arm : arms[k]) out += arm.leave;
        // A waypoint on a one-way road has out-degree 1 too, but is no destination.
        const bool dest = out == 1 && n.kind != RoadNodeKind::waypoint;
        if (n.kind == RoadNodeKind::waypoint) ++st.waypoints;
        if (n.kind == RoadNodeKind::dead_end) ++st.dead_ends;
        if (n.kind == RoadNodeKind::boundary) ++st.boundary;
        if (n.kind == RoadNodeKind::destination) ++st.destinations;
        const NodeId v = add(dest ? NodeKind::destination : NodeKind::changepoint, n.pos, to_string(n.kind), k);
        if (!n.name.empty()) sam.node(v).extra["name"] = n.name;
        single[k] = v;
        for (auto& arm : arms[k]) {
            arm.sam_node = v;
            arm.pos = n.pos;
        }
    }

    auto edge = [&](NodeId a, NodeId b, int beh, int slot, std::int64_t osmid, double length) {
        EdgeProps ep;
        ep.behaviour = beh;
        ep.slot = slot;
        if (osmid != 0) ep.extra["osmid"] = std::to_string(osmid);
        std::ostringstream l;
        l.precision(6);
        l << std::fixed << length;
        ep.extra["length"] = l.str();
        sam.add_edge(a, b, std::move(ep));
    };

    // The arm of road r at its from (or to) end.
    auto end_arm = [&](std::size_t r, bool at_from) -> const Arm& {
        const Road& road = net.roads[r];
        for (const auto& arm : arms[static_cast<std::size_t>(at_from ? road.from : road.to)])
            if (arm.road == r && arm.at_from == at_from) return arm;
        throw std::logic_error("road end without an arm");
    };
    // Go-forward edges along each road, between the nodes at its two ends.
    for (std::size_t r = 0; r < net.roads.size(); ++r) {
        const Road& road = net.roads[r];
        const Arm* a = &end_arm(r, true);
        const Arm* b = &end_arm(r, false);
        if (a->sam_node == b->sam_node) continue;
        const double len = std::abs(b->along - a->along);
        // The heading at an arm node travelling away from its cluster is the opposite of the
        // one towards the centre; at a single node it points at the next node.
        auto slot_away = [&](const Arm& arm, const Arm& to, int key) {
            const auto& n = net.nodes[static_cast<std::size_t>(key)];
            if (is_cluster(n.kind)) return slot_of(arm.pos.px - n.pos.px, arm.pos.py - n.pos.py);
            if (n.kind == RoadNodeKind::waypoint && arms[static_cast<std::size_t>(key)].size() == 2) {
                // Two headings along the road: the tangent through the waypoint and its opposite.
                const auto& al = arms[static_cast<std::size_t>(key)];
                const Arm& other = &al[0] == &arm ? al[1] : al[0];
                const Arm& far = end_arm(other.road, !other.at_from);
                const double ux = to.pos.px - arm.pos.px, uy = to.pos.py - arm.pos.py;
                const double vx = far.pos.px - arm.pos.px, vy = far.pos.py - arm.pos.py;
                const double lu = std::hypot(ux, uy), lv = std::hypot(vx, vy);
                if (lu > 0 && lv > 0) return slot_of(ux / lu - vx / lv, uy / lu - vy / lv);
            }
            return slot_of(to.pos.px - arm.pos.px, to.pos.py - arm.pos.py);
        };
        if (road.forward) edge(a->sam_node, b->sam_node, fwd, slot_away(*a, *b, road.from), road.osmid, len);
        if (road.backward) edge(b->sam_node, a->sam_node, fwd, slot_away(*b, *a, road.to), road.osmid, len);
    }

    // Turn edges inside each cluster: from each arm, heading towards the centre, to every
    // other arm, labelled by the turn angle arm -> centre -> other arm.
    // An exit dropped one way (more than 3 per heading) drops its reverse too, so that every
    // edge keeps its reverse wherever the roads allow both directions.
    struct Planned {
        std::size_t from, to;
        int behaviour, slot;
    };
    for (std::size_t k = 0; k < net.nodes.size(); ++k) {
        const auto& n = net.nodes[k];
        if (!is_cluster(n.kind)) continue;
        std::vector<Planned> planned;
        for (std::size_t i = 0; i < arms[k].size(); ++i) {
            const Arm& a = arms[k][i];
            if (!a.arrive) continue;
            std::vector<std::size_t> exits;
            std::vector<double> turns;
            for (std::size_t j = 0; j < arms[k].size(); ++j) {
                if (j == i || !arms[k][j].leave) continue;
                const double t =
                    turn_angle_deg(a.pos.px, a.pos.py, n.pos.px, n.pos.py, arms[k][j].pos.px, arms[k][j].pos.py);
                if (std::abs(t) >= opt.uturn_deg) {
                    ++st.uturns;  // back along (nearly) the arriving road: not a behaviour
                    continue;
                }
                exits.push_back(j);
                turns.push_back(t);
            }
            bool conflict = false;
            const auto beh = assign_behaviours(turns, opt.turn_threshold_deg, set, conflict);
            st.resolved_conflicts += conflict;
            const int slot = slot_of(n.pos.px - a.pos.px, n.pos.py - a.pos.py);
            for (std::size_t e = 0; e < exits.size(); ++e) {
                if (beh[e] < 0) {
                    ++st.dropped_exits;
                    continue;
                }
                planned.push_back({i, exits[e], beh[e], slot});
            }
        }
        for (const auto& p : planned) {
            const Arm& a = arms[k][p.from];
            const Arm& b = arms[k][p.to];
            const bool reverse_allowed = b.arrive && a.leave;
            bool reverse_planned = false;
            for (const auto& q : planned) reverse_planned = reverse_planned || (q.from == p.to && q.to == p.from);
            if (reverse_allowed && !reverse_planned) {
                ++st.dropped_exits;
                continue;
            }
            edge(a.sam_node, b.sam_node, p.behaviour, p.slot, 0, mdist(a.pos, n.pos) + mdist(n.pos, b.pos));
        }
    }
    if (stats) *stats = st;
    return sam;
}

}  // namespace

Sam build_sam(const RoadNetwork& net, const GeoFrame& frame, const SamBuildOptions& opt, SamBuildStats* stats) {
    return build_sam_impl(net, &frame, opt, stats);
}

Sam build_sam(const RoadNetwork& net, const SamBuildOptions& opt, SamBuildStats* stats) {
    return build_sam_impl(net, nullptr, opt, stats);
}

}  // namespace sam::osm
