#include "sam/sim/episode.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sam/error.hpp"
#include "sam/synth/random.hpp"

namespace sam::sim {

namespace {

struct Projection {
    double distance = std::numeric_limits<double>::infinity();
    double s = 0.0;  // arclength along the polyline
    Vec2 foot{0, 0};  // nearest point of the polyline
};

Projection project(const std::vector<Vec2>& line, const Vec2& p) {
    Projection best;
    double s0 = 0.0;
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
        const Vec2 a = line[i], b = line[i + 1];
        const Vec2 ab = b - a;
        const double len2 = ab.squaredNorm();
        const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
        const double d = (a + t * ab - p).norm();
        if (d < best.distance) best = {d, s0 + t * std::sqrt(len2), a + t * ab};
        s0 += std::sqrt(len2);
    }
    return best;
}

double polyline_distance(const std::vector<Vec2>& line, const Vec2& p) {
    if (line.size() == 1) return (line[0] - p).norm();
    return project(line, p).distance;
}

double polyline_length(const std::vector<Vec2>& line) {
    double l = 0;
    for (std::size_t i = 0; i + 1 < line.size(); ++i) l += (line[i + 1] - line[i]).norm();
    return l;
}

// The path of a route edge in the world: the corridor centre-line between its ends when both lie
// on one (corridor edges may bend gently), else the straight segment.
std::vector<Vec2> edge_path(const SimWorld& world, const Vec2& a, const Vec2& b) {
    constexpr double on_line = 0.3;
    double best = std::numeric_limits<double>::infinity();
    std::vector<Vec2> out{a, b};
    for (const auto& line : world.centre_lines()) {
        if (line.size() < 3) continue;  // straight lines add nothing to the segment
        const auto pa = project(line, a), pb = project(line, b);
        if (pa.distance > on_line || pb.distance > on_line || pa.distance + pb.distance >= best) continue;
        best = pa.distance + pb.distance;
        std::vector<Vec2> sub{a};
        double s = 0.0;
        std::vector<std::pair<double, Vec2>> inner;
        for (std::size_t i = 0; i < line.size(); ++i) {
            if (i > 0) s += (line[i] - line[i - 1]).norm();
            if (s > std::min(pa.s, pb.s) && s < std::max(pa.s, pb.s)) inner.emplace_back(s, line[i]);
        }
        if (pa.s > pb.s) std::reverse(inner.begin(), inner.end());
        for (const auto& [si, p] : inner) sub.push_back(p);
        sub.push_back(b);
        out = std::move(sub);
    }
    return out;
}

// The acceptable paths of a route edge: its centre-line path (edge_path) and, for an edge from one
// corridor onto another at a junction (a turn between two arm changepoints), the way through the
// junction: a -> junction centre -> b along the two centre-lines. The chord between two arm
// nodes cuts the junction's corner by up to 0.64 corridor widths, so a robot that turns at the
// junction centre (as it should) would otherwise count as having strayed.
std::vector<std::vector<Vec2>> edge_paths(const SimWorld& world, const Vec2& a, const Vec2& b) {
    std::vector<std::vector<Vec2>> out{edge_path(world, a, b)};
    if (out.front().size() > 2) return out;  // both ends on one centre-line
    constexpr double on_line = 0.3, shared = 0.5;
    double best = std::numeric_limits<double>::infinity();
    std::vector<Vec2> via;
    for (const auto& la : world.centre_lines()) {
        if (la.size() < 2 || project(la, a).distance > on_line) continue;
        for (const auto& lb : world.centre_lines()) {
            if (&la == &lb || lb.size() < 2 || project(lb, b).distance > on_line) continue;
            for (const Vec2& ja : {la.front(), la.back()})
                for (const Vec2& jb : {lb.front(), lb.back()}) {
                    if ((ja - jb).norm() > shared) continue;
                    const Vec2 j = 0.5 * (ja + jb);
                    const double len = (j - a).norm() + (b - j).norm();
                    if (len < best && len < 2.5 * std::max(1.0, (b - a).norm())) {
                        best = len;
                        via = {a, j, b};
                    }
                }
        }
    }
    if (!via.empty()) out.push_back(std::move(via));
    // One end on a corridor centre-line, the other beside it (a door changepoint and its
    // door-stem, which may lie metres apart along the corridor): along the corridor to the
    // other end's foot on the centre-line, then across.
    constexpr double beside = 4.0;
    for (const auto& l : world.centre_lines()) {
        if (l.size() < 2) continue;
        const auto pa = project(l, a), pb = project(l, b);
        if (pa.distance <= on_line && pb.distance > on_line && pb.distance < beside)
            out.push_back({a, pb.foot, b});
        else if (pb.distance <= on_line && pa.distance > on_line && pa.distance < beside)
            out.push_back({a, pa.foot, b});
    }
    return out;
}

double heading(const Vec2& from, const Vec2& to) { return std::atan2(to.y() - from.y(), to.x() - from.x()); }

}  // namespace

const char* to_string(FailureKind kind) {
    switch (kind) {
    case FailureKind::none: return "none";
    case FailureKind::behaviour: return "behaviour";
    case FailureKind::controller: return "controller";
    }
    return "none";
}

Vec2 node_position(const Sam& truth, NodeId v) {
    const auto& n = truth.node(v);
    if (!n.geo_x || !n.geo_y) throw Error("truth SAM node '" + n.id + "' has no geo_x/geo_y (world position)");
    return {*n.geo_x, *n.geo_y};
}

EpisodeResult run_episode(const SimWorld& world, const Sam& truth, const Route& route, const Policy& policy,
                          const EpisodeOptions& options, std::uint64_t seed, Trace* trace) {
    if (auto why = check_route(truth, route); !why.empty()) throw Error("run_episode: bad route: " + why);
    const std::size_t n_nodes = route.nodes.size();
    const std::size_t n_edges = route.edges.size();
    auto radius_at = [&](const Vec2& p) { return std::clamp(1.1 * world.clearance(p.x(), p.y()), 0.6, 2.0); };

    std::vector<Vec2> pos(n_nodes);
    std::vector<double> rad(n_nodes);
    for (std::size_t k = 0; k < n_nodes; ++k) {
        pos[k] = node_position(truth, route.nodes[k]);
        rad[k] = radius_at(pos[k]);
    }
    const auto all_nodes = truth.nodes();
    std::vector<Vec2> all_pos;
    std::vector<double> all_rad;
    for (auto v : all_nodes) {
        all_pos.push_back(node_position(truth, v));
        all_rad.push_back(radius_at(all_pos.back()));
    }
    std::vector<char> inside(all_nodes.size(), 0);
    auto mark_inside = [&](const Vec2& p) {
        for (std::size_t j = 0; j < all_nodes.size(); ++j) inside[j] = (p - all_pos[j]).norm() <= all_rad[j];
    };
    mark_inside(pos[0]);
    std::vector<std::vector<std::vector<Vec2>>> paths(n_edges);
    double route_length = 0.0;
    for (std::size_t i = 0; i < n_edges; ++i) {
        paths[i] = edge_paths(world, pos[i], pos[i + 1]);
        route_length += polyline_length(paths[i].front());
    }
    const double time_limit = options.time_factor * route_length / options.robot.max_speed + options.time_slack;
    const double dt = 1.0 / options.depth.rate_hz;

    auto facing = [&](std::size_t k) {
        // Heading at route node k along the next route edge (the last node: along the last edge).
        return k + 1 < n_nodes ? heading(pos[k], pos[k + 1]) : heading(pos[k - 1], pos[k]);
    };

    Robot robot(options.robot, Pose{pos[0].x(), pos[0].y(), facing(0)}, seed);
    synth::Rng sensor_rng(synth::Rng::mix(seed, 3));
    BehaviourController controller(options.depth, options.controller);

    EpisodeResult res;
    res.route_nodes = static_cast<int>(n_nodes);
    std::size_t idx = 0;          // route edge being traversed; route.nodes[idx] is the last transited
    int transited = 1;            // the start counts: the robot is there
    bool all_transited = false;
    bool ok_behaviour = false;    // edge idx's behaviour adopted since entering node idx's disc
    bool success = false;
    bool ended = false;
    double best_dist = (Vec2(robot.pose().x, robot.pose().y) - pos[1]).norm();
    double last_progress_t = 0.0;
    nav::Command last_command;
    bool have_command = false;
    double t = 0.0;

    auto edge_command = [&](std::size_t i) { return nav::Command::of(truth.edge(route.edges[i]).behaviour); };
    auto log = [&](const std::string& ev) {
        if (trace && !trace->steps.empty()) {
            auto& e = trace->steps.back().event;
            e += e.empty() ? ev : "; " + ev;
        }
    };
    auto fail = [&](FailureKind kind, const std::string& why) {
        if (res.first_failure == FailureKind::none) {
            res.first_failure = kind;
            res.first_failure_reason = why;
        }
        if (trace) trace->failures.push_back(robot.pose());
        log(std::string(to_string(kind)) + " failure: " + why);
        if (kind == FailureKind::behaviour || !options.operator_corrects) {
            res.failure = kind;
            res.reason = why;
            if (kind == FailureKind::controller && res.controller_failures == 0) {
                res.transited_nav = transited;
                res.first_controller_failure_t = t;
            }
            if (kind == FailureKind::controller) ++res.controller_failures;
            ended = true;
            return;
        }
        if (res.controller_failures == 0) {
            res.transited_nav = transited;
            res.first_controller_failure_t = t;
        }
        ++res.controller_failures;
        // Operator correction: carry the robot to the next route node, facing along the next edge.
        const std::size_t k = idx + 1;
        robot.teleport(Pose{pos[k].x(), pos[k].y(), facing(k)});
        mark_inside(pos[k]);
        controller.reset();
        ++transited;
        if (k + 1 >= n_nodes) {
            all_transited = true;
        } else {
            idx = k;
            ok_behaviour = controller.adopted() == edge_command(idx);
            best_dist = (pos[idx + 1] - pos[k]).norm();
        }
        last_progress_t = t;
        log("operator moved the robot to route node " + std::to_string(k));
    };

    while (!ended) {
        const Pose p = robot.pose();
        const Vec2 here(p.x, p.y);
        nav::Frame frame;
        frame.t = t;
        frame.depth = render_depth(world, p.x, p.y, p.theta, options.depth, sensor_rng);
        frame.odom_distance = robot.odom_distance();
        frame.odom_yaw = robot.odom_yaw();
        Truth truth_now;
        truth_now.pose = p;
        truth_now.index = static_cast<int>(idx);
        truth_now.edge = route.edges[idx];
        truth_now.distance = (here - pos[idx + 1]).norm();
        truth_now.near = truth_now.distance <= options.near_distance;
        truth_now.final_edge = idx + 1 == n_edges;
        const nav::Command cmd = policy(frame, truth_now);
        if (!have_command || !(cmd == last_command)) {
            ++res.commands;
            last_command = cmd;
            have_command = true;
        }
        if (trace) trace->steps.push_back({t, p, cmd, controller.adopted(), static_cast<int>(idx), {}});
        ++res.steps;

        if (cmd.kind == nav::Command::Kind::stop) {
            const double d = (here - pos.back()).norm();
            const bool at_goal = d <= options.goal_distance && world.line_of_sight(here, pos.back());
            const bool done = all_transited || (idx + 1 == n_edges && at_goal);
            if (done && at_goal) {
                if (!all_transited) ++transited;
                all_transited = true;
                success = true;
                log("stop at the goal");
                break;
            }
            fail(FailureKind::behaviour, "stop issued " + std::to_string(d) + " m from the goal");
            break;
        }

        const Control u = controller.update(frame, cmd);
        if (!all_transited && controller.adopted() == edge_command(idx)) ok_behaviour = true;
        robot.drive(world, u.v, u.omega, dt);
        t += dt;

        const Pose q = robot.pose();
        const Vec2 now(q.x, q.y);
        // Progress: transit route nodes in order.
        while (!all_transited) {
            const std::size_t k = idx + 1;
            const bool last = k + 1 == n_nodes;
            const double d = (now - pos[k]).norm();
            if (!(d <= rad[k] || (last && d <= options.goal_distance && world.line_of_sight(now, pos[k])))) break;
            ++transited;
            log("transit " + std::to_string(k));
            if (last) {
                all_transited = true;
                break;
            }
            idx = k;
            ok_behaviour = controller.adopted() == edge_command(idx);
            best_dist = (now - pos[idx + 1]).norm();
            last_progress_t = t;
        }
        if (!all_transited) {
            // Deviation: into another node's disc, or off the current edge.
            // Only entering counts: the robot may still be inside the disc of the node before the
            // one just transited (discs of a cluster overlap the robot's path).
            std::string why;
            for (std::size_t j = 0; j < all_nodes.size(); ++j) {
                const auto v = all_nodes[j];
                const bool in = (now - all_pos[j]).norm() <= all_rad[j];
                const bool entered = in && !inside[j];
                inside[j] = in;
                if (!entered || !why.empty() || v == route.nodes[idx] || v == route.nodes[idx + 1]) continue;
                why = "entered node " + truth.node(v).id + " instead of " + truth.node(route.nodes[idx + 1]).id;
            }
            if (why.empty()) {
                double off = std::numeric_limits<double>::infinity();
                for (const auto& path : paths[idx]) off = std::min(off, polyline_distance(path, now));
                if (off > std::max(2.0, 1.5 * rad[idx + 1]))
                    why = "strayed " + std::to_string(off) + " m from edge " + std::to_string(idx);
            }
            if (!why.empty()) {
                fail(ok_behaviour ? FailureKind::controller : FailureKind::behaviour, why);
                continue;
            }
            const double d = (now - pos[idx + 1]).norm();
            if (d < best_dist - options.stuck_progress) {
                best_dist = d;
                last_progress_t = t;
            } else if (t - last_progress_t > options.stuck_time) {
                fail(FailureKind::controller, "stuck: no progress towards node " + std::to_string(idx + 1));
                continue;
            }
        }
        if (t > time_limit) {
            if (res.first_failure == FailureKind::none) {
                res.first_failure = FailureKind::controller;
                res.first_failure_reason = "time limit";
            }
            if (res.controller_failures == 0) {
                res.transited_nav = transited;
                res.first_controller_failure_t = t;
            }
            ++res.controller_failures;
            res.failure = FailureKind::controller;
            res.reason = "time limit";
            if (trace) trace->failures.push_back(q);
            log("controller failure: time limit");
            break;
        }
    }

    res.transited_hl = transited;
    if (res.controller_failures == 0) res.transited_nav = transited;
    res.success_hl = success && res.failure == FailureKind::none;
    res.success_nav = res.success_hl && res.controller_failures == 0;
    res.pc_hl = static_cast<double>(res.transited_hl) / static_cast<double>(n_nodes);
    res.pc_nav = static_cast<double>(res.transited_nav) / static_cast<double>(n_nodes);
    res.sim_time = t;
    res.collisions = robot.collisions();
    res.distance = robot.distance_driven();
    return res;
}

}  // namespace sam::sim
