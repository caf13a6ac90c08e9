#include "sam/nodes/node_model.hpp"

#include <stdexcept>

#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/nn/model_file.hpp"

namespace sam::nodes {

nlohmann::json NodeNetOptions::to_json() const {
    return {{"encoder", encoder.to_json()},
            {"head_hidden", head_hidden},
            {"projection_hidden", projection_hidden},
            {"projection_dim", projection_dim},
            {"patch_size", patch_size}};
}

NodeNetOptions NodeNetOptions::from_json(const nlohmann::json& j) {
    try {
        NodeNetOptions o;
        o.encoder = nn::MobileNetV2Options::from_json(j.at("encoder"));
        o.head_hidden = j.at("head_hidden").get<std::vector<int>>();
        o.projection_hidden = j.at("projection_hidden").get<std::vector<int>>();
        o.projection_dim = j.at("projection_dim").get<int>();
        o.patch_size = j.at("patch_size").get<int>();
        if (o.patch_size < 3 || o.patch_size % 2 == 0) throw std::invalid_argument("patch_size must be odd and >= 3");
        return o;
    } catch (const nlohmann::json::exception& e) {
        throw std::invalid_argument(std::string("node architecture: ") + e.what());
    }
}

NodeNetImpl::NodeNetImpl(const NodeNetOptions& options) : m_options(options) {
    m_encoder = register_module("encoder", nn::MobileNetV2(options.encoder));
    m_pool = m_encoder->output_size(options.patch_size);
    if (m_pool < 1) throw std::invalid_argument("patch too small for the encoder");
    const int c = m_encoder->out_channels();
    m_head = register_module("head", nn::MlpHead(c, options.head_hidden, 1));
    m_projection = register_module("projection", nn::MlpHead(c, options.projection_hidden, options.projection_dim));
}

torch::Tensor NodeNetImpl::pooled(const torch::Tensor& x) {
    auto f = m_encoder->forward(x);
    // A patch's encoder output is m_pool x m_pool; averaging it with a stride-1 window keeps
    // the dense pass identical to the patch pass.
    if (m_pool > 1) f = torch::avg_pool2d(f, {m_pool, m_pool}, {1, 1});
    return f;
}

torch::Tensor NodeNetImpl::features(const torch::Tensor& patches) { return pooled(patches).flatten(1); }

torch::Tensor NodeNetImpl::forward(const torch::Tensor& patches) {
    return m_head->forward(pooled(patches)).flatten();
}

torch::Tensor NodeNetImpl::embed(const torch::Tensor& patches) {
    auto z = m_projection->forward(features(patches));
    return torch::nn::functional::normalize(z, torch::nn::functional::NormalizeFuncOptions().dim(1));
}

torch::Tensor NodeNetImpl::dense(const torch::Tensor& image) {
    return m_head->forward(pooled(image)).squeeze(0).squeeze(0);
}

NodeModelParams NodeModelParams::defaults_for(const std::string& map_type) {
    NodeModelParams p;
    p.map_type = map_type;
    if (map_type == "sketch") {
        p.cluster_radius = 30;  // validated on AS6_L5 + COM2_L3: 12 px splits junction blobs
        return p;
    }
    if (map_type == "floorplan") {
        p.positive_radius = 10;
        p.cluster_radius = 10;
        return p;
    }
    if (map_type == "satellite") {
        p.grid_step = 1.0;
        p.positive_radius = 2.5;
        p.cluster_radius = 20;
        p.match_radius = 50;
        return p;
    }
    throw UsageError("unknown map type '" + map_type + "' (sketch, floorplan or satellite)");
}

nlohmann::json NodeModelParams::to_json() const {
    return {{"map_type", map_type},         {"input_scale", input_scale},     {"grid_step", grid_step},
            {"threshold", threshold},       {"cluster_radius", cluster_radius}, {"min_convexity", min_convexity},
            {"positive_radius", positive_radius}, {"match_radius", match_radius},
            {"views", views}};
}

NodeModelParams NodeModelParams::from_json(const nlohmann::json& j) {
    NodeModelParams p;
    p.map_type = j.at("map_type").get<std::string>();
    p.input_scale = j.at("input_scale").get<double>();
    p.grid_step = j.at("grid_step").get<double>();
    p.threshold = j.at("threshold").get<double>();
    p.cluster_radius = j.at("cluster_radius").get<double>();
    p.min_convexity = j.at("min_convexity").get<double>();
    p.positive_radius = j.at("positive_radius").get<double>();
    p.match_radius = j.at("match_radius").get<double>();
    p.views = j.value("views", 1);  // cards before test-time views read one
    if (!valid_views(p.views)) throw std::invalid_argument("views must be 1, 2, 4 or 8");
    if (p.input_scale <= 0 || p.input_scale > 4 || p.grid_step <= 0 || p.cluster_radius <= 0)
        throw std::invalid_argument("node parameter out of range");
    return p;
}

std::string NodeModel::to_bytes() {
    card["model_type"] = "node";
    card["architecture"] = net->options().to_json();
    card["params"] = params.to_json();
    card["patch_size"] = net->options().patch_size;
    card["input_scale"] = params.input_scale;
    card["channels"] = net->options().encoder.in_channels();
    card["grid_step"] = params.grid_step;
    card["threshold"] = params.threshold;
    return nn::serialize_model(card, *net);
}

void NodeModel::save(const std::string& path, bool overwrite) { io::write_all(path, to_bytes(), overwrite); }

NodeModel NodeModel::from_bytes(const std::string& bytes, const std::string& name) {
    nn::ModelFile file = nn::parse_model_file(bytes, name, "node");
    NodeModel m;
    try {
        m.net = NodeNet(NodeNetOptions::from_json(file.card.at("architecture")));
        m.params = NodeModelParams::from_json(file.card.at("params"));
    } catch (const std::exception& e) {
        throw FormatError(name, 0, std::string("bad node model card: ") + e.what());
    }
    nn::load_weights(*m.net, file);
    m.net->eval();
    m.card = std::move(file.card);
    return m;
}

NodeModel NodeModel::load(const std::string& path) { return from_bytes(io::read_all(path), io::display_name(path)); }

}  // namespace sam::nodes
