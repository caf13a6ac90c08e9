#include "sam/sim/collect.hpp"

#include <deque>

#include "sam/sim/oracle.hpp"
#include "sam/synth/random.hpp"

namespace sam::sim {

std::vector<nav::GlnSample> collect_gln_samples(const WorldCase& wc, const CollectOptions& options, std::uint64_t seed,
                                                CollectStats* stats) {
    std::vector<nav::GlnSample> out;
    CollectStats local;
    synth::Rng rng(seed ^ 0x5a4d5f676c6e5f31ull);
    const auto& g = wc.truth.graph();
    int route_no = 0;
    for (Difficulty d : {Difficulty::easy, Difficulty::medium, Difficulty::hard}) {
        const auto routes = make_routes(wc.truth, d, options.routes_per_difficulty, seed + 101ull * static_cast<std::uint64_t>(d));
        for (const auto& route : routes) {
            std::deque<nav::Frame> recent;
            int frame_no = 0;
            Policy oracle = make_oracle(wc.truth, route);
            Policy record = [&](const nav::Frame& f, const Truth& truth) {
                recent.push_back(f);
                while (recent.size() > static_cast<std::size_t>(options.frames)) recent.pop_front();
                if (frame_no++ % std::max(1, options.stride) == 0) {
                    EdgeId centre = truth.edge;
                    if (options.recentre_p > 0 && rng.uniform() < options.recentre_p) {
                        // An edge before or after the true one.
                        std::vector<EdgeId> near_edges;
                        for (auto e : boost::make_iterator_range(boost::out_edges(boost::target(truth.edge, g), g)))
                            near_edges.push_back(e);
                        for (auto e : boost::make_iterator_range(boost::in_edges(boost::source(truth.edge, g), g)))
                            near_edges.push_back(e);
                        if (!near_edges.empty()) {
                            centre = near_edges[static_cast<std::size_t>(rng.integer(0, static_cast<int>(near_edges.size()) - 1))];
                            ++local.recentred;
                        }
                    }
                    nav::GlnSample s;
                    s.crop = nav::make_crop(wc.truth, centre, options.crop);
                    s.target = s.crop.index_of(truth.edge);
                    if (s.target >= 0) {
                        s.frames = nav::stack_frames(std::vector<nav::Frame>(recent.begin(), recent.end()), options.frames,
                                                     static_cast<int>(f.depth.size()));
                        s.near = truth.near ? 1 : 0;
                        local.near += static_cast<std::size_t>(s.near);
                        out.push_back(std::move(s));
                    }
                }
                return oracle(f, truth);
            };
            const auto result =
                run_episode(wc.world, wc.truth, route, record, options.episode, seed * 31ull + static_cast<std::uint64_t>(route_no++));
            ++local.episodes;
            local.oracle_successes += result.success_nav;
        }
    }
    local.samples = out.size();
    if (stats) {
        stats->episodes += local.episodes;
        stats->oracle_successes += local.oracle_successes;
        stats->samples += local.samples;
        stats->near += local.near;
        stats->recentred += local.recentred;
    }
    return out;
}

}  // namespace sam::sim
