// Oracle episodes of the navigation simulator (lib/sim) on test-seed worlds: the behaviour
// controller's success rate per route difficulty, and the simulation speed.
//   build/eval/sam-sim-bench [FIRST_SEED=200000] [WORLDS=20] [ROUTES_PER_WORLD=1] [PICTURE_DIR]
// One route of each difficulty per world and repeat (world seed s: floorplan world s, routes
// seeded by s and the repeat). Prints a table on stdout; with PICTURE_DIR, one PNG per episode
// and the failures' reasons on stderr.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "sam/sim/episode.hpp"
#include "sam/sim/oracle.hpp"
#include "sam/sim/picture.hpp"
#include "sam/sim/routes.hpp"
#include "sam/sim/world.hpp"
#include "sam/synth/dataset.hpp"

int main(int argc, char** argv) {
    using namespace sam::sim;
    const std::uint64_t first = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 200000;
    const int worlds = argc > 2 ? std::atoi(argv[2]) : 20;
    const int repeats = argc > 3 ? std::atoi(argv[3]) : 1;
    const std::string pictures = argc > 4 ? argv[4] : "";

    struct Tally {
        int n = 0, hl = 0, nav = 0;
        double pc_hl = 0, pc_nav = 0, sim_s = 0;
        int collisions = 0;
    };
    Tally tally[3];
    double sim_total = 0, wall_sim = 0, wall_setup = 0;
    for (int w = 0; w < worlds; ++w) {
        const std::uint64_t seed = first + static_cast<std::uint64_t>(w);
        const auto a = std::chrono::steady_clock::now();
        const auto map = sam::synth::generate_map(sam::synth::MapType::floorplan, seed);
        const SimWorld world = SimWorld::from_world(map.world);
        const auto& truth = map.rendering.gt.sam;
        const auto b = std::chrono::steady_clock::now();
        wall_setup += std::chrono::duration<double>(b - a).count();
        for (int d = 0; d < 3; ++d) {
            const auto diff = static_cast<Difficulty>(d);
            const auto routes = make_routes(truth, diff, repeats, seed);
            for (std::size_t r = 0; r < routes.size(); ++r) {
                Trace trace;
                const auto c = std::chrono::steady_clock::now();
                const auto res = run_episode(world, truth, routes[r], make_oracle(truth, routes[r]), EpisodeOptions{},
                                             seed * 31 + static_cast<std::uint64_t>(r), pictures.empty() ? nullptr : &trace);
                const auto e = std::chrono::steady_clock::now();
                wall_sim += std::chrono::duration<double>(e - c).count();
                sim_total += res.sim_time;
                auto& t = tally[d];
                ++t.n;
                t.hl += res.success_hl;
                t.nav += res.success_nav;
                t.pc_hl += res.pc_hl;
                t.pc_nav += res.pc_nav;
                t.sim_s += res.sim_time;
                t.collisions += res.collisions;
                if (!pictures.empty()) {
                    const std::string name = pictures + "/sim_" + std::to_string(seed) + "_" + to_string(diff) + "_" +
                                             std::to_string(r) + ".png";
                    write_episode_picture(name, world, truth, routes[r], &trace, {});
                    std::fprintf(stderr, "%s nav=%d hl=%d pc=%.2f cf=%d first=%s '%s' end='%s' t=%.0f coll=%d\n",
                                 name.c_str(), res.success_nav, res.success_hl, res.pc_nav, res.controller_failures,
                                 to_string(res.first_failure), res.first_failure_reason.c_str(), res.reason.c_str(),
                                 res.sim_time, res.collisions);
                    if (std::getenv("SAM_SIM_TRACE") && !res.success_nav) {
                        for (std::size_t k = 0; k < routes[r].nodes.size(); ++k) {
                            const auto v = routes[r].nodes[k];
                            const auto p = node_position(truth, v);
                            std::fprintf(stderr, "  node %zu %s %s (%.2f %.2f) next-beh %d\n", k, truth.node(v).id.c_str(),
                                         truth.node(v).extra.count("role") ? truth.node(v).extra.at("role").c_str() : "?",
                                         p.x(), p.y(),
                                         k < routes[r].edges.size() ? truth.edge(routes[r].edges[k]).behaviour : -1);
                        }
                        for (const auto& st : trace.steps)
                            std::fprintf(stderr, "  t=%.1f (%.2f %.2f %.0f) cmd=%d ad=%d i=%d %s\n", st.t, st.pose.x, st.pose.y,
                                         st.pose.theta * 57.3, st.command.kind == sam::nav::Command::Kind::stop ? -1 : st.command.behaviour,
                                         st.adopted.kind == sam::nav::Command::Kind::stop ? -1 : st.adopted.behaviour, st.index,
                                         st.event.c_str());
                    }
                }
            }
        }
    }
    std::printf("difficulty episodes SR-HL SR-Nav PC-HL PC-Nav mean_sim_s collisions/episode\n");
    for (int d = 0; d < 3; ++d) {
        const auto& t = tally[d];
        if (t.n == 0) continue;
        std::printf("%-10s %8d %5.3f %6.3f %5.3f %6.3f %10.1f %8.2f\n", to_string(static_cast<Difficulty>(d)), t.n,
                    double(t.hl) / t.n, double(t.nav) / t.n, t.pc_hl / t.n, t.pc_nav / t.n, t.sim_s / t.n,
                    double(t.collisions) / t.n);
    }
    std::printf("simulated %.0f s in %.2f s of episodes: %.0fx real time (world generation %.2f s)\n", sim_total,
                wall_sim, wall_sim > 0 ? sim_total / wall_sim : 0.0, wall_setup);
    return 0;
}
