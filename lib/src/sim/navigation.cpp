#include "sam/sim/navigation.hpp"

#include <cmath>
#include <limits>
#include <set>

#include "sam/error.hpp"
#include "sam/nav/planner.hpp"
#include "sam/sim/oracle.hpp"
#include "sam/synth/dataset.hpp"

namespace sam::sim {

const char* to_string(SamSource s) {
    switch (s) {
        case SamSource::annotated: return "annotated";
        case SamSource::floorplan: return "floorplan";
        case SamSource::sketch: return "sketch";
    }
    return "?";
}

SamSource parse_sam_source(const std::string& t) {
    if (t == "annotated") return SamSource::annotated;
    if (t == "floorplan") return SamSource::floorplan;
    if (t == "sketch") return SamSource::sketch;
    throw UsageError("unknown SAM source '" + t + "' (annotated, floorplan or sketch)");
}

const char* to_string(Localiser l) {
    switch (l) {
        case Localiser::oracle: return "oracle";
        case Localiser::sls: return "sls";
        case Localiser::sls_aug: return "sls-aug";
        case Localiser::gln_heu: return "gln-heu";
    }
    return "?";
}

Localiser parse_localiser(const std::string& t) {
    if (t == "oracle") return Localiser::oracle;
    if (t == "sls") return Localiser::sls;
    if (t == "sls-aug") return Localiser::sls_aug;
    if (t == "gln-heu") return Localiser::gln_heu;
    throw UsageError("unknown localiser '" + t + "' (oracle, sls, sls-aug or gln-heu)");
}

WorldCase make_world_case(std::uint64_t seed, bool with_sketch) {
    WorldCase wc;
    wc.seed = seed;
    auto fp = synth::generate_map(synth::MapType::floorplan, seed);
    wc.world = SimWorld::from_world(fp.world);
    wc.truth = std::move(fp.rendering.gt.sam);
    if (with_sketch) wc.sketch = std::move(synth::generate_map(synth::MapType::sketch, seed).rendering.gt.sam);
    return wc;
}

namespace {

// The sketch annotation's node for truth node v: the nearest one of the same kind within 1.5 m
// of its world position (each rendering places arm nodes node_k corridor widths out in its own
// pixels, so twins sit a little apart in metres).
std::optional<NodeId> sketch_twin(const WorldCase& wc, NodeId v) {
    const auto& n = wc.truth.node(v);
    if (!n.geo_x || !n.geo_y) return std::nullopt;
    std::optional<NodeId> best;
    double best_d = 1.5;
    for (auto s : wc.sketch.nodes()) {
        const auto& m = wc.sketch.node(s);
        if (m.kind != n.kind || !m.geo_x || !m.geo_y) continue;
        const double d = std::hypot(*m.geo_x - *n.geo_x, *m.geo_y - *n.geo_y);
        if (d < best_d) {
            best_d = d;
            best = s;
        }
    }
    return best;
}

}  // namespace

std::vector<Route> table_routes(const WorldCase& wc, Difficulty d, int count, std::uint64_t seed) {
    std::vector<Route> out;
    std::set<std::vector<NodeId>> seen;
    // make_routes gives distinct routes; ask for more and keep those drawable on the sketch.
    for (int attempt = 0; attempt < 4 && static_cast<int>(out.size()) < count; ++attempt) {
        for (auto& r : make_routes(wc.truth, d, 3 * count, seed + 7919ull * static_cast<std::uint64_t>(attempt))) {
            if (static_cast<int>(out.size()) >= count) break;
            bool ok = sketch_twin(wc, r.nodes.front()).has_value();
            for (NodeId g : r.goals) ok = ok && sketch_twin(wc, g).has_value();
            if (ok && seen.insert(r.nodes).second) out.push_back(std::move(r));
        }
    }
    return out;
}

std::optional<NodeId> map_node(const WorldCase& wc, SamSource source, const Sam& nav, NodeId v, double radius_px) {
    if (source == SamSource::annotated) return v;
    double x = wc.truth.node(v).x, y = wc.truth.node(v).y;
    if (source == SamSource::sketch) {
        auto s = sketch_twin(wc, v);
        if (!s) return std::nullopt;
        x = wc.sketch.node(*s).x;
        y = wc.sketch.node(*s).y;
    }
    std::optional<NodeId> best;
    double best_d = radius_px;
    for (auto u : nav.nodes()) {
        const auto& n = nav.node(u);
        if (n.kind != wc.truth.node(v).kind) continue;
        const double dd = std::hypot(n.x - x, n.y - y);
        if (dd <= best_d) {
            best_d = dd;
            best = u;
        }
    }
    return best;
}

NavRun run_navigation(const WorldCase& wc, const Route& route, SamSource source, const Sam& nav, Localiser localiser,
                      nav::EdgeScorer* scorer, nav::NavigatorOptions options, const EpisodeOptions& episode,
                      std::uint64_t seed, Trace* trace, const ExternalNavigator& external) {
    NavRun run;
    if (localiser == Localiser::oracle) {
        run.result = run_episode(wc.world, wc.truth, route, make_oracle(wc.truth, route), episode, seed, trace);
        return run;
    }
    if (!scorer && !external) throw std::invalid_argument("run_navigation: an SLS localiser needs a scorer");
    auto fail = [&](const std::string& why) {
        run.setup_error = why;
        run.result.route_nodes = static_cast<int>(route.nodes.size());
        run.result.transited_hl = run.result.transited_nav = 1;
        run.result.pc_hl = run.result.pc_nav = 1.0 / std::max<double>(1.0, static_cast<double>(route.nodes.size()));
        run.result.failure = run.result.first_failure = FailureKind::behaviour;
        run.result.reason = run.result.first_failure_reason = why;
        return run;
    };
    // Destinations are given to the map reader, so they sit where the annotation has them;
    // waypoint changepoints are matched within Table I's radius.
    const auto start = map_node(wc, source, nav, route.nodes.front(), 5.0);
    if (!start) return fail("the start destination is not in the SAM");
    std::vector<NodeId> goals;
    for (NodeId g : route.goals) {
        const bool dest = wc.truth.node(g).kind == NodeKind::destination;
        auto m = map_node(wc, source, nav, g, dest ? 5.0 : 20.0);
        if (!m) return fail("goal " + wc.truth.node(g).id + " has no counterpart in the SAM");
        goals.push_back(*m);
    }
    const auto first = nav::plan_from_node(nav, *start, goals.front(), options.plan);
    if (!first || first->edges.empty()) return fail("the SAM has no route from the start to the first goal");
    if (external) {
        run.result = run_episode(wc.world, wc.truth, route, external(nav, first->edges.front(), goals), episode, seed, trace);
        return run;
    }
    options.switching = localiser == Localiser::gln_heu ? nav::Switching::heuristic : nav::Switching::proximity;
    nav::Navigator navigator(nav, *scorer, options);
    try {
        navigator.start(first->edges.front(), goals);
    } catch (const Error& e) {
        return fail(e.what());
    }
    Policy policy = [&navigator](const nav::Frame& f, const Truth&) { return navigator.step(f).command; };
    run.result = run_episode(wc.world, wc.truth, route, policy, episode, seed, trace);
    return run;
}

void NavSummary::add(const NavRun& run) {
    ++episodes;
    sr_hl += run.result.success_hl;
    sr_nav += run.result.success_nav;
    pc_hl += run.result.pc_hl;
    pc_nav += run.result.pc_nav;
    if (!run.setup_error.empty()) ++setup_failures;
    else if (run.result.failure == FailureKind::behaviour) ++behaviour_failures;
    if (run.result.first_failure == FailureKind::controller || run.result.controller_failures > 0) ++controller_failures;
}

void NavSummary::finish() {
    if (episodes == 0) return;
    const double n = episodes;
    sr_hl /= n;
    sr_nav /= n;
    pc_hl /= n;
    pc_nav /= n;
}

}  // namespace sam::sim
