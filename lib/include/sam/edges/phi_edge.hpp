// phi_edge (the paper's "Edge prediction"): a MobileNetV2 encoder and a 3-layer MLP that turn the
// crop around a node, with its K nearest neighbours rasterised, into a K x N score matrix
// (N = heading slots x behaviours), followed by the Sinkhorn layer. One network per crop scale;
// an EdgeModel holds all scales of one map type and is stored in the shared model-file format.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "sam/edges/neighbours.hpp"
#include "sam/edges/refine.hpp"
#include "sam/edges/sinkhorn.hpp"
#include "sam/graph/sam.hpp"
#include "sam/nn/mlp.hpp"
#include "sam/nn/mobilenet.hpp"

namespace sam::edges {

struct PhiEdgeOptions {
    CropOptions crop;
    double width_mult = 0.35;
    std::vector<int> head_hidden = {128, 128};  // two hidden layers: a 3-layer MLP
    int pool = 4;                               // encoder output pooled to pool x pool cells
    int num_behaviours = 3;
    int num_slots = 2;
    int projection_dim = 64;                    // SupCon projection head
    double init_dustbin = 1.0;

    int num_classes() const { return num_behaviours * num_slots; }
    int in_channels() const { return crop.encoding == Encoding::stacked ? 3 + crop.k : 4; }
    nn::MobileNetV2Options encoder_options() const;
    nlohmann::json to_json() const;
    static PhiEdgeOptions from_json(const nlohmann::json& j);  // std::invalid_argument on bad fields
};

class PhiEdgeImpl : public torch::nn::Module {
public:
    explicit PhiEdgeImpl(const PhiEdgeOptions& options);
    // stacked: x (B, 3+K, S, S); per_neighbour: x (B, K, 4, S, S). Returns scores (B, K, N).
    torch::Tensor scores(const torch::Tensor& x);
    // L2-normalised SupCon embeddings: stacked (B, D) per node; per_neighbour (B*K, D) per
    // neighbour row.
    torch::Tensor embed(const torch::Tensor& x);
    const torch::Tensor& dustbin() const { return m_dustbin; }
    const PhiEdgeOptions& options() const { return m_options; }

private:
    torch::Tensor features(const torch::Tensor& x);  // (M, C * pool * pool)
    PhiEdgeOptions m_options;
    nn::MobileNetV2 m_encoder{nullptr};
    nn::MlpHead m_head{nullptr};
    nn::MlpHead m_projection{nullptr};
    torch::Tensor m_dustbin;
};
TORCH_MODULE(PhiEdge);

// All scales of one map type, smallest window first.
class EdgeModelImpl : public torch::nn::Module {
public:
    explicit EdgeModelImpl(const std::vector<PhiEdgeOptions>& scales);
    // Takes trained networks (smallest window first) as they are.
    explicit EdgeModelImpl(const std::vector<PhiEdge>& nets);
    std::size_t size() const { return m_nets.size(); }
    PhiEdge& net(std::size_t i) { return m_nets.at(i); }
    const std::vector<PhiEdgeOptions>& scale_options() const { return m_options; }

private:
    std::vector<PhiEdgeOptions> m_options;
    std::vector<PhiEdge> m_nets;
};
TORCH_MODULE(EdgeModel);

// A loaded edge model with what inference needs from its card.
struct LoadedEdgeModel {
    EdgeModel model{nullptr};
    BehaviourSet behaviours;
    double threshold = 0.5;
    nlohmann::json card;
    std::string name;  // file name
};

// The card's "architecture" for these scales.
nlohmann::json edge_architecture(const std::vector<PhiEdgeOptions>& scales);
// Reads a model file of type "edge" (sam::nn::read_model_file) and builds the model in eval
// mode. Throws FormatError naming the file on a bad or mismatching file.
LoadedEdgeModel load_edge_model(const std::string& path);
LoadedEdgeModel load_edge_model_bytes(const std::string& bytes, const std::string& name);

struct PredictOptions {
    double threshold = -1;       // < 0: the model's
    int batch = 32;              // nodes per forward pass
    SinkhornOptions sinkhorn;
    std::vector<int> only_scales;  // empty: all; else indices of the scales to run (ablation)
    // Drop candidates whose path through the map's free space is longer than max_detour times
    // their length (refine.hpp), before the scales are merged; none when null or max_detour <= 0.
    const FreeSpace* free_space = nullptr;
    double max_detour = 0;
};

struct PredictStats {
    std::vector<std::size_t> per_scale_candidates;
    std::vector<std::size_t> per_scale_kept;
    std::size_t predicted = 0, reverse_added = 0, removed = 0;
    std::size_t blocked = 0;  // candidates dropped by the free-space check
    int max_sinkhorn_iterations = 0;
};

// Predicts the edges of `sam`'s nodes on the map (8-bit BGR), replacing any edges it has:
// every scale's phi_edge + Sinkhorn, thresholded; the scales merged (merge_scales); then made
// bidirectional with the structural constraint enforced (assemble). Edges carry the
// assignment probability as score and the window of their scale.
PredictStats predict_edges(LoadedEdgeModel& model, const cv::Mat& map, Sam& sam, const PredictOptions& options = {});

// The node list of a SAM in vertex order.
std::vector<NodePoint> node_points(const Sam& sam);

}  // namespace sam::edges
