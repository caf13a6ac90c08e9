// phi_node: a MobileNetV2 encoder with a 4-layer MLP head scoring the patch centred on a point
// (likelihood that the point is a changepoint), plus the projection head used by SupCon
// pre-training, and its model file (sam/nn/model_file.hpp, model_type "node").
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <torch/torch.h>

#include "sam/nn/mlp.hpp"
#include "sam/nn/mobilenet.hpp"

namespace sam::nodes {

struct NodeNetOptions {
    NodeNetOptions() { encoder.stages(default_stages()); }
    // Six inverted residual blocks, stride 4: a 41 px patch pools a 2 x 2 map. Small enough to
    // train on two shared CPU cores in minutes.
    static std::vector<nn::StageSetting> default_stages() { return {{1, 16, 1, 1}, {6, 24, 2, 2}, {6, 32, 2, 1}}; }
    nn::MobileNetV2Options encoder;
    std::vector<int> head_hidden{64, 32, 16};  // 4 linear layers with the output
    std::vector<int> projection_hidden{64};
    int projection_dim = 32;
    int patch_size = 41;  // pixels of the (scaled) input; odd so that the patch has a centre.
                          // 41 at scale 1/3 covers 123 native px (reference: 121).

    nlohmann::json to_json() const;
    // Throws std::invalid_argument on a malformed architecture.
    static NodeNetOptions from_json(const nlohmann::json& j);
};

class NodeNetImpl : public torch::nn::Module {
public:
    explicit NodeNetImpl(const NodeNetOptions& options = {});
    // Patches (N, C, P, P) -> changepoint logits (N).
    torch::Tensor forward(const torch::Tensor& patches);
    // Patches -> L2-normalised projection embeddings (N, projection_dim), for SupCon.
    torch::Tensor embed(const torch::Tensor& patches);
    // Pooled encoder features of patches (N, C).
    torch::Tensor features(const torch::Tensor& patches);
    // A zero-padded image (1, C, H, W) -> logit map (h, w) where cell (j, i) is exactly the
    // logit of the patch whose top-left corner is at (S j, S i), S = stride().
    torch::Tensor dense(const torch::Tensor& image);
    int stride() const { return m_encoder->total_stride(); }
    const NodeNetOptions& options() const { return m_options; }
    nn::MobileNetV2& encoder() { return m_encoder; }
    nn::MlpHead& head() { return m_head; }
    nn::MlpHead& projection() { return m_projection; }

private:
    torch::Tensor pooled(const torch::Tensor& x);
    NodeNetOptions m_options;
    nn::MobileNetV2 m_encoder{nullptr};
    nn::MlpHead m_head{nullptr};
    nn::MlpHead m_projection{nullptr};
    int m_pool = 1;
};
TORCH_MODULE(NodeNet);

// Inference parameters stored with a node model (defaults per map type: defaults_for()).
struct NodeModelParams {
    std::string map_type = "sketch";
    double input_scale = 1.0 / 3;  // the map is resized by this before patches are taken
    double grid_step = 2.5;       // native pixels between scored points
    double threshold = 0.9;       // beta_cp
    double cluster_radius = 12;   // native pixels: no cluster member farther from its seed
    double min_convexity = 0.6;   // member area / convex hull area while growing
    double positive_radius = 15;  // training: native pixels around a changepoint
    double match_radius = 20;     // evaluation: Table I match distance
    int views = 1;                // dense scoring: dihedral test-time views (1, 2, 4 or 8)
    static bool valid_views(int v) { return v == 1 || v == 2 || v == 4 || v == 8; }

    // Reference-based defaults: sketch / floorplan / satellite. Throws UsageError otherwise.
    static NodeModelParams defaults_for(const std::string& map_type);
    nlohmann::json to_json() const;
    static NodeModelParams from_json(const nlohmann::json& j);
};

struct NodeModel {
    NodeNet net{nullptr};
    NodeModelParams params;
    nlohmann::json card;  // whole card as read or to be written (training data, metrics, ...)

    // Card = `card` with architecture and params filled in; model_type "node".
    void save(const std::string& path, bool overwrite = true);
    // Throws IoError / FormatError (wrong file, type, version, architecture, weights).
    static NodeModel load(const std::string& path);
    static NodeModel from_bytes(const std::string& bytes, const std::string& name);
    std::string to_bytes();
};

// A map resized by the model's input scale; native pixel x maps to scaled (x + 0.5) sx - 0.5.
struct ScaledMap {
    cv::Mat image;  // 8-bit BGR
    double sx = 1;
    double sy = 1;
    cv::Point2d to_scaled(double x, double y) const { return {(x + 0.5) * sx - 0.5, (y + 0.5) * sy - 0.5}; }
};
// Area-averaged resize (none at scale 1); grey and BGRA inputs become BGR.
ScaledMap scale_map(const cv::Mat& image, double scale);

}  // namespace sam::nodes
