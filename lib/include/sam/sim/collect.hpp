// Training data for the Graph Localisation Network: frames and SAM crops recorded while the
// oracle drives routes through generated worlds, labelled with the true edge pose and whether
// the robot is near that edge's end (SYSTEM.md section 5).
#pragma once

#include <cstdint>
#include <vector>

#include "sam/nav/crop.hpp"
#include "sam/nav/gln.hpp"
#include "sam/sim/episode.hpp"
#include "sam/sim/navigation.hpp"

namespace sam::sim {

struct CollectOptions {
    int frames = 10;                 // history per sample (the GLN's T)
    int routes_per_difficulty = 2;   // routes of each difficulty per world
    int stride = 2;                  // keep every stride-th frame
    // Crops re-centred on an edge next to the true one (before or after it) with this
    // probability, as if localisation had drifted (SLS-Aug, GraphNav's crop augmentation).
    double recentre_p = 0.0;
    nav::CropOptions crop;
    EpisodeOptions episode;
};

struct CollectStats {
    int episodes = 0, oracle_successes = 0;
    std::size_t samples = 0, near = 0, recentred = 0;
};

// Samples from oracle episodes on one world. Deterministic in seed.
std::vector<nav::GlnSample> collect_gln_samples(const WorldCase& wc, const CollectOptions& options, std::uint64_t seed,
                                                CollectStats* stats = nullptr);

}  // namespace sam::sim
