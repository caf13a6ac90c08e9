// Training of phi_edge (SYSTEM.md section 3): samples of a node's crop with its neighbours and
// their ground-truth classes, augmentation that moves the neighbour channels with the map,
// SupCon pre-training of the encoder, then fine-tuning with the assignment loss of the paper's
// equation (2).
#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include "sam/edges/phi_edge.hpp"
#include "sam/graph/sam.hpp"

namespace sam::edges {

// One annotated map.
struct EdgeTrainMap {
    std::string name;
    cv::Mat image;  // 8-bit BGR
    Sam gt;
};

struct AugmentOptions {
    double max_rotation_rad = 3.14159265358979;  // uniform in [-max, max]
    double min_scale = 0.85, max_scale = 1.15;   // CropTransform::scale
    bool mirror = true;
    double jitter = 6.0;                          // centre shift radius, map pixels
    double colour = 0.15;                         // brightness/contrast jitter amplitude
    // Node noise, so that the network learns the nodes the node stage really gives (a fraction
    // node_noise of the samples): every node moved by a Gaussian of node_jitter px per axis,
    // each neighbour missing with probability node_drop, and next to each node with probability
    // node_spurious a spurious changepoint (no edges) at spurious_min..spurious_max px.
    double node_noise = 0.0;
    double node_jitter = 0.0;
    double node_drop = 0.0;
    double node_spurious = 0.0;
    double spurious_min = 15.0, spurious_max = 40.0;
};

// A noisy copy of one map's nodes and node v's out-edges for AugmentOptions' node noise:
// v is kept (it is *v after the call), dropped nodes take their edges with them, spurious nodes
// are changepoints with no edges.
void perturb_nodes(std::vector<NodePoint>& nodes, std::vector<std::pair<int, int>>& out, int& v,
                   std::mt19937_64& rng, const AugmentOptions& a);

// A training sample of one node at one scale.
struct EdgeSample {
    torch::Tensor x;        // network input (render_input layout)
    std::vector<int> cls;   // per neighbour slot (size K): class in [0, N) or -1 (no edge / padding)
    int valid = 0;          // neighbours present
    int junction = 0;       // SupCon label of the node: bitmask of its behaviours
};

// Ground-truth out-edges of every node: dst -> class (slot * B + behaviour), first edge wins.
std::vector<std::vector<std::pair<int, int>>> out_classes(const Sam& gt);

// The sample of node v under transform t: mirroring maps each behaviour b to
// BehaviourSet::mirrored(b) (turn-left <-> turn-right) in the same heading slot; rotation and
// scale move neighbour discs and map alike (they share one affine map). A class claimed by two
// neighbours (an annotation that breaks the structural constraint) is kept for the nearer one.
EdgeSample make_sample(const cv::Mat& prepared, const std::vector<NodePoint>& nodes,
                       const std::vector<std::pair<int, int>>& out, int v, const CropOptions& crop,
                       const BehaviourSet& set, const CropTransform& t);

// A random transform for AugmentOptions.
CropTransform random_transform(std::mt19937_64& rng, const AugmentOptions& a);

// Per-sample loss of equation (2), invariant to the arbitrary labelling of the two heading slots:
// the smaller of the losses against the target and against the target with slots 0 and 1
// swapped. log_plan (B, K+1, N+1); cls (B, K) int64 with -1 for none; valid (B, K) bool.
torch::Tensor slot_invariant_loss(const torch::Tensor& log_plan, const torch::Tensor& cls, const torch::Tensor& valid,
                                  int num_behaviours, int num_slots);

struct EdgeTrainOptions {
    PhiEdgeOptions net;
    AugmentOptions augment;
    std::uint64_t seed = 1;
    bool supcon = true;
    int supcon_steps = 200;
    int supcon_batch = 32;      // nodes per step (two views each)
    double supcon_lr = 1e-3;
    double temperature = 0.1;
    int steps = 1000;           // fine-tuning steps
    int batch = 32;
    double lr = 1e-3;
    int sinkhorn_iterations = 20;
    double time_budget_s = 0;   // > 0: stop each phase's share of the budget early
};

struct EdgeTrainReport {
    int supcon_steps_done = 0;
    int steps_done = 0;
    double supcon_loss = 0;     // mean over the last 50 steps
    double loss = 0;            // mean over the last 50 steps
    double seconds = 0;
};

// phase "supcon" | "assign", step, steps, running loss.
using TrainProgress = std::function<void(const std::string&, int, int, double)>;

// Trains one scale's network from scratch on the maps. Deterministic for a seed on one thread.
PhiEdge train_phi_edge(const std::vector<EdgeTrainMap>& maps, const EdgeTrainOptions& options,
                       EdgeTrainReport* report = nullptr, const TrainProgress& progress = {});

}  // namespace sam::edges

namespace sam::edges {

// Annotated maps from `source`, a folder or a manifest (io::list_maps), each resampled by its
// manifest scale; map_type for reference JSON whose entry names none. Throws IoError /
// FormatError naming the file.
std::vector<EdgeTrainMap> load_edge_maps(const std::string& source, const std::string& map_type = {});

// Keeps (keep = true) or drops maps by name. Throws std::invalid_argument for a name that
// matches no map.
std::vector<EdgeTrainMap> select_edge_maps(const std::vector<EdgeTrainMap>& maps, const std::vector<std::string>& names,
                                           bool keep);

}  // namespace sam::edges

#include "sam/eval/evaluate.hpp"

namespace sam::edges {

// (B) and (C) counts of an edge model on annotated maps with the paper's protocol: edges
// predicted on the annotated nodes, compared as directed (src, dst) and (src, dst, behaviour).
struct EdgeValidation {
    eval::Counts edges;       // (B)
    eval::Counts behaviours;  // (C)
    double seconds = 0;       // prediction time, all maps
    std::vector<std::pair<std::string, eval::TaskCounts>> per_map;
};
EdgeValidation validate_edge_model(LoadedEdgeModel& model, const std::vector<EdgeTrainMap>& maps,
                                   const PredictOptions& options = {});

}  // namespace sam::edges
