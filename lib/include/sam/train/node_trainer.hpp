// Training phi_node: SupCon pre-training of encoder + projection head on two augmented views,
// then fine-tuning of encoder + classification head with binary cross-entropy.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sam/nodes/node_model.hpp"
#include "sam/nodes/predict.hpp"
#include "sam/train/augment.hpp"
#include "sam/train/dataset.hpp"
#include "sam/train/sampler.hpp"

namespace sam::train {

struct TrainProgress {
    std::string phase;  // "pretrain" / "finetune"
    int step = 0;       // 1-based, within the phase
    int steps = 0;
    double loss = 0;    // running mean of the last steps
    double elapsed_s = 0;
    double eta_s = 0;   // whole run
};

struct NodeTrainOptions {
    nodes::NodeModelParams params = nodes::NodeModelParams::defaults_for("sketch");
    nodes::NodeNetOptions net;
    SamplerOptions sampler;
    AugmentOptions augment;
    bool pretrain = true;
    int pretrain_steps = 250;
    int finetune_steps = 500;
    int batch = 32;
    double pretrain_lr = 2e-3;  // Adam, cosine decay
    double finetune_lr = 2e-3;
    double temperature = 0.1;
    std::uint64_t seed = 1;
    int threads = 2;
    std::string checkpoint;     // "" = none; else written every checkpoint_every steps
    int checkpoint_every = 100;
    bool resume = false;        // continue from checkpoint when it exists
    std::function<void(const TrainProgress&)> progress;  // called every step
};

// Trains on maps (positive radius from params unless sampler's is set explicitly by the caller)
// and returns the model with the card's "training" section filled (data, seed, steps, time).
// Deterministic for a seed on one thread. Throws std::invalid_argument when there is no
// changepoint to learn from, sam::Error on checkpoint trouble.
nodes::NodeModel train_node_model(const std::vector<TrainingMap>& maps, const NodeTrainOptions& options);

// Task (A) counts: changepoints matched one-to-one within radius. Greedy on increasing
// distance (a stand-in for the Hungarian matching of lib/eval; equal on well-separated nodes).
struct MatchCounts {
    int predicted = 0;
    int annotated = 0;
    int matched = 0;
    double precision() const { return predicted ? static_cast<double>(matched) / predicted : 0.0; }
    double recall() const { return annotated ? static_cast<double>(matched) / annotated : 0.0; }
    double f1() const { const double p = precision(), r = recall(); return p + r > 0 ? 2 * p * r / (p + r) : 0.0; }
    MatchCounts& operator+=(const MatchCounts& o) { predicted += o.predicted; annotated += o.annotated; matched += o.matched; return *this; }
};
MatchCounts match_greedy(const std::vector<cv::Point2d>& predicted, const std::vector<cv::Point2d>& annotated, double radius);

// Validation of a model on maps: counts at the model's threshold and cluster radius, or
// (tune = true) at the pair with the best F1 on these maps, which is written into model.params.
struct Validation {
    MatchCounts counts;
    double threshold = 0;
    double cluster_radius = 0;
    std::vector<std::string> maps;
};
Validation validate_node_model(nodes::NodeModel& model, const std::vector<TrainingMap>& maps, bool tune);

}  // namespace sam::train
