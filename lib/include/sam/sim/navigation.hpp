// Navigation episodes as Table II runs them (SYSTEM.md section 5, docs/sim.md): a generated
// world, its truth SAM, a route on it, the SAM the robot navigates with (the annotated one or a
// predicted one of the world's floor-plan or sketch rendering), and a localiser: the oracle, or
// the SAM Localisation System (SLS, SLS-Aug, GLN-Heu) of sam/nav closing the loop.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sam/graph/sam.hpp"
#include "sam/nav/sls.hpp"
#include "sam/sim/episode.hpp"
#include "sam/sim/routes.hpp"
#include "sam/sim/world.hpp"

namespace sam::sim {

// Which SAM the robot is given. annotated: the truth SAM itself (the world's floor-plan
// annotation); floorplan / sketch: a SAM in that rendering's pixels (predicted by sam-read, or
// the rendering's own annotation when no prediction is given).
enum class SamSource { annotated, floorplan, sketch };
const char* to_string(SamSource s);
SamSource parse_sam_source(const std::string& text);  // UsageError otherwise

enum class Localiser { oracle, sls, sls_aug, gln_heu };
const char* to_string(Localiser l);
Localiser parse_localiser(const std::string& text);  // "oracle", "sls", "sls-aug", "gln-heu"

// One generated indoor world, ready to drive in.
struct WorldCase {
    std::uint64_t seed = 0;
    SimWorld world;
    Sam truth;             // floor-plan annotation: pixels of the floor-plan rendering, geo_x/y metres
    Sam sketch;            // the sketch rendering's annotation (same world, fewer rooms drawn); empty without
};
WorldCase make_world_case(std::uint64_t seed, bool with_sketch = true);

// Routes of a difficulty whose ends (and waypoints) also exist in the sketch annotation, so
// that every row of Table II drives the same routes. Deterministic in seed.
std::vector<Route> table_routes(const WorldCase& wc, Difficulty d, int count, std::uint64_t seed);

// The node of `nav` that stands for truth node v: for the annotated source v itself; else the
// nearest node of the same kind within radius_px of v's position in that rendering's pixels.
std::optional<NodeId> map_node(const WorldCase& wc, SamSource source, const Sam& nav, NodeId v, double radius_px);

struct NavRun {
    EpisodeResult result;
    std::string setup_error;  // the route could not even start on this SAM (counted as a failure)
};

// Drives `route` with the given SAM and localiser. For SLS localisers `scorer` is the GLN and
// `options` its navigator settings (switching is set from the localiser). A route whose goals
// have no counterpart in `nav`, or no route in `nav`, fails at once with PC of the start only.
// `external`, when given, replaces the in-process navigator: it gets the SAM, the start edge
// pose and the goals and returns the policy (sam-nav sim --pipe drives `sam-nav run` with it).
using ExternalNavigator = std::function<Policy(const Sam& nav, EdgeId start, const std::vector<NodeId>& goals)>;
NavRun run_navigation(const WorldCase& wc, const Route& route, SamSource source, const Sam& nav, Localiser localiser,
                      nav::EdgeScorer* scorer, nav::NavigatorOptions options, const EpisodeOptions& episode,
                      std::uint64_t seed, Trace* trace = nullptr, const ExternalNavigator& external = {});

// Sums over episodes.
struct NavSummary {
    int episodes = 0;
    double sr_hl = 0, pc_hl = 0, sr_nav = 0, pc_nav = 0;  // fractions in [0, 1]
    int behaviour_failures = 0, controller_failures = 0, setup_failures = 0;
    void add(const NavRun& run);
    void finish();  // turns sums into means
};

}  // namespace sam::sim
