// Training phi_road on annotated maps: random crops, the road target drawn from the SAM's
// edges (road_target), dihedral and colour augmentation, per-pixel binary cross-entropy over
// the scored pixels. Deterministic for a seed.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sam/io/map_list.hpp"
#include "sam/roads/road_model.hpp"

namespace sam::roads {

struct RoadTrainProgress {
    int step = 0, steps = 0;
    double loss = 0;  // running mean
    double elapsed_s = 0, eta_s = 0;
};

struct RoadTrainOptions {
    RoadModelParams params;
    RoadNetOptions net;
    int steps = 3000;
    int batch = 8;
    int crop = 96;           // px at the model's scale (a multiple of the net's)
    double lr = 2e-3;        // Adam, cosine decay
    double pos_weight = 2.0;  // BCE weight of road pixels (roads are ~10% of a map)
    std::uint64_t seed = 1;
    std::function<void(const RoadTrainProgress&)> progress;
};

// Maps as io::load_map gives them (already at their manifest scale); each is resized by
// params.input_scale. Crops are drawn in proportion to map area. The card's "training" section
// names the maps and the recipe. Throws std::invalid_argument when no map has an edge.
RoadModel train_road_model(const std::vector<io::AnnotatedMap>& maps, const RoadTrainOptions& options);

// Pixel precision / recall of road (target 1 against 0; the band between is not scored) on
// maps at a threshold; tune = also pick the threshold with the best F1 (written to params).
struct RoadValidation {
    double threshold = 0.5;
    double precision = 0, recall = 0, f1 = 0;
    std::vector<std::string> maps;
};
RoadValidation validate_road_model(RoadModel& model, const std::vector<io::AnnotatedMap>& maps, bool tune);

}  // namespace sam::roads
