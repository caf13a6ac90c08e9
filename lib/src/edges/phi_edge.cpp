#include "sam/edges/phi_edge.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "sam/edges/assemble.hpp"
#include "sam/error.hpp"
#include "sam/nn/model_file.hpp"
#include "sam/nn/runtime.hpp"

namespace sam::edges {

nn::MobileNetV2Options PhiEdgeOptions::encoder_options() const {
    // Four stride-2 steps (stem + three stages): a 64 px input ends at 4 x 4 cells. Same
    // padding: crops are scored one by one, so the dense-evaluation property of valid padding
    // buys nothing here.
    nn::MobileNetV2Options o(in_channels());
    o.width_mult(width_mult);
    o.stages({{1, 16, 1, 1}, {6, 24, 2, 2}, {6, 32, 2, 2}, {6, 64, 2, 2}});
    o.valid_padding(false);
    return o;
}

nlohmann::json PhiEdgeOptions::to_json() const {
    return {{"window", crop.window},
            {"input_size", crop.input_size},
            {"k", crop.k},
            {"min_distance", crop.min_distance},
            {"mark_radius", crop.mark_radius},
            {"encoding", to_string(crop.encoding)},
            {"width_mult", width_mult},
            {"head_hidden", head_hidden},
            {"pool", pool},
            {"num_behaviours", num_behaviours},
            {"num_slots", num_slots},
            {"projection_dim", projection_dim},
            {"encoder", encoder_options().to_json()}};
}

PhiEdgeOptions PhiEdgeOptions::from_json(const nlohmann::json& j) {
    try {
        PhiEdgeOptions o;
        o.crop.window = j.at("window").get<int>();
        o.crop.input_size = j.at("input_size").get<int>();
        o.crop.k = j.at("k").get<int>();
        o.crop.min_distance = j.at("min_distance").get<double>();
        o.crop.mark_radius = j.at("mark_radius").get<double>();
        o.crop.encoding = parse_encoding(j.at("encoding").get<std::string>());
        o.width_mult = j.at("width_mult").get<double>();
        o.head_hidden = j.at("head_hidden").get<std::vector<int>>();
        o.pool = j.at("pool").get<int>();
        o.num_behaviours = j.at("num_behaviours").get<int>();
        o.num_slots = j.at("num_slots").get<int>();
        o.projection_dim = j.at("projection_dim").get<int>();
        if (o.crop.window < 8 || o.crop.input_size < 16 || o.crop.k < 1 || o.pool < 1 || o.num_behaviours < 1 ||
            o.num_slots < 1 || o.width_mult <= 0 || o.projection_dim < 1)
            throw std::invalid_argument("edge network field out of range");
        return o;
    } catch (const nlohmann::json::exception& e) {
        throw std::invalid_argument(std::string("edge network: ") + e.what());
    }
}

PhiEdgeImpl::PhiEdgeImpl(const PhiEdgeOptions& options) : m_options(options) {
    m_encoder = register_module("encoder", nn::MobileNetV2(options.encoder_options()));
    const int feat = m_encoder->out_channels() * options.pool * options.pool;
    const int out = options.crop.encoding == Encoding::stacked ? options.crop.k * options.num_classes()
                                                               : options.num_classes();
    m_head = register_module("head", nn::MlpHead(feat, options.head_hidden, out));
    const std::vector<int> proj_hidden = {options.head_hidden.empty() ? 128 : options.head_hidden[0]};
    m_projection = register_module("projection", nn::MlpHead(feat, proj_hidden, options.projection_dim));
    m_dustbin = register_parameter("dustbin", torch::full({}, options.init_dustbin));
}

torch::Tensor PhiEdgeImpl::features(const torch::Tensor& x) {
    auto f = m_encoder->forward(x);
    f = torch::adaptive_avg_pool2d(f, {m_options.pool, m_options.pool});
    return f.flatten(1);
}

torch::Tensor PhiEdgeImpl::scores(const torch::Tensor& x) {
    const int64_t k = m_options.crop.k, n = m_options.num_classes();
    if (m_options.crop.encoding == Encoding::stacked) {
        auto s = m_head->forward(features(x));
        return s.reshape({x.size(0), k, n});
    }
    const int64_t b = x.size(0);
    auto flat = x.reshape({b * x.size(1), x.size(2), x.size(3), x.size(4)});
    return m_head->forward(features(flat)).reshape({b, x.size(1), n});
}

torch::Tensor PhiEdgeImpl::embed(const torch::Tensor& x) {
    torch::Tensor f;
    if (m_options.crop.encoding == Encoding::stacked) {
        f = features(x);
    } else {
        f = features(x.reshape({x.size(0) * x.size(1), x.size(2), x.size(3), x.size(4)}));
    }
    return torch::nn::functional::normalize(m_projection->forward(f),
                                            torch::nn::functional::NormalizeFuncOptions().dim(1));
}

EdgeModelImpl::EdgeModelImpl(const std::vector<PhiEdgeOptions>& scales) : m_options(scales) {
    if (scales.empty()) throw std::invalid_argument("edge model: no scales");
    for (std::size_t i = 0; i < scales.size(); ++i)
        m_nets.push_back(register_module("scale" + std::to_string(i), PhiEdge(scales[i])));
}

EdgeModelImpl::EdgeModelImpl(const std::vector<PhiEdge>& nets) {
    if (nets.empty()) throw std::invalid_argument("edge model: no scales");
    for (std::size_t i = 0; i < nets.size(); ++i) {
        m_options.push_back(nets[i]->options());
        m_nets.push_back(register_module("scale" + std::to_string(i), nets[i]));
    }
}

nlohmann::json edge_architecture(const std::vector<PhiEdgeOptions>& scales) {
    nlohmann::json a = {{"type", "phi_edge_multiscale"}, {"scales", nlohmann::json::array()}};
    for (const auto& s : scales) a["scales"].push_back(s.to_json());
    return a;
}

namespace {
LoadedEdgeModel build(const nn::ModelFile& file) {
    LoadedEdgeModel m;
    m.name = file.name;
    m.card = file.card;
    std::vector<PhiEdgeOptions> scales;
    try {
        const auto& arch = file.card.at("architecture");
        if (arch.value("type", std::string()) != "phi_edge_multiscale")
            throw std::invalid_argument("architecture type is not phi_edge_multiscale");
        for (const auto& s : arch.at("scales")) scales.push_back(PhiEdgeOptions::from_json(s));
        m.behaviours = BehaviourSet::from_spec(file.card.at("behaviours").get<std::string>());
        m.threshold = file.card.value("threshold", 0.5);
        for (const auto& s : scales)
            if (s.num_behaviours != static_cast<int>(m.behaviours.size()))
                throw std::invalid_argument("behaviour count differs from the network's");
        m.model = EdgeModel(scales);
    } catch (const std::exception& e) {
        throw FormatError(file.name, 0, std::string("bad edge model card: ") + e.what());
    }
    nn::load_weights(*m.model, file);
    m.model->eval();
    return m;
}
}  // namespace

LoadedEdgeModel load_edge_model(const std::string& path) { return build(nn::read_model_file(path, "edge")); }

LoadedEdgeModel load_edge_model_bytes(const std::string& bytes, const std::string& name) {
    return build(nn::parse_model_file(bytes, name, "edge"));
}

std::vector<NodePoint> node_points(const Sam& sam) {
    std::vector<NodePoint> out;
    for (auto v : sam.nodes()) out.push_back({sam.node(v).x, sam.node(v).y, sam.node(v).kind == NodeKind::destination});
    return out;
}

PredictStats predict_edges(LoadedEdgeModel& model, const cv::Mat& map, Sam& sam, const PredictOptions& options) {
    torch::NoGradGuard no_grad;
    model.model->eval();
    // The edges are replaced wholesale, so the graph takes the model's behaviour set.
    if (!(sam.behaviours() == model.behaviours)) sam.props().behaviours = model.behaviours;
    const auto nodes = node_points(sam);
    const double threshold = options.threshold >= 0 ? options.threshold : model.threshold;
    const int nb = static_cast<int>(model.behaviours.size());
    std::vector<std::vector<CandidateEdge>> per_scale(model.model->size());
    PredictStats st;
    // Free-space check of a candidate, one path search per unordered pair of nodes.
    std::map<std::pair<int, int>, bool> passable_pairs;
    auto passable = [&](const CandidateEdge& c) {
        if (!options.free_space || options.max_detour <= 0) return true;
        const auto key = std::minmax(c.src, c.dst);
        auto it = passable_pairs.find(key);
        if (it == passable_pairs.end()) {
            const auto& a = nodes[static_cast<std::size_t>(c.src)];
            const auto& b = nodes[static_cast<std::size_t>(c.dst)];
            const double r = options.free_space->detour({a.x, a.y}, {b.x, b.y}, options.max_detour);
            it = passable_pairs.emplace(key, std::isnan(r) || r <= options.max_detour).first;
        }
        return it->second;
    };
    for (std::size_t s = 0; s < model.model->size(); ++s) {
        if (!options.only_scales.empty() &&
            std::find(options.only_scales.begin(), options.only_scales.end(), static_cast<int>(s)) == options.only_scales.end())
            continue;
        auto& net = model.model->net(s);
        const auto& o = net->options();
        const auto prepared = prepare_map(map, o.crop);
        const int batch = std::max(1, options.batch);
        // The batches are independent forward passes, run side by side (nn::parallel_tasks),
        // each on one thread: the plans do not depend on the thread count. They are decoded
        // afterwards in node order (the free-space cache is not shared between threads).
        const std::size_t per = static_cast<std::size_t>(batch), batches = (nodes.size() + per - 1) / per;
        std::vector<std::vector<std::vector<Neighbour>>> nbrs(batches);
        std::vector<torch::Tensor> plans(batches);
        std::vector<int> used(batches, 0);
        nn::parallel_tasks(batches, [&](std::size_t b) {
            const std::size_t start = b * per, end = std::min(nodes.size(), start + per);
            std::vector<torch::Tensor> inputs;
            for (std::size_t v = start; v < end; ++v) {
                nbrs[b].push_back(select_neighbours(nodes, static_cast<int>(v), o.crop));
                inputs.push_back(render_input(prepared, nodes[v], nbrs[b].back(), o.crop));
            }
            auto x = torch::stack(inputs);
            auto valid = torch::zeros({static_cast<int64_t>(inputs.size()), o.crop.k}, torch::kBool);
            for (std::size_t i = 0; i < nbrs[b].size(); ++i)
                valid[static_cast<int64_t>(i)].slice(0, 0, static_cast<int64_t>(nbrs[b][i].size())).fill_(true);
            plans[b] = sinkhorn_converged(net->scores(x), net->dustbin(), options.sinkhorn, valid, &used[b]);
        });
        for (std::size_t b = 0; b < batches; ++b) {
            st.max_sinkhorn_iterations = std::max(st.max_sinkhorn_iterations, used[b]);
            for (std::size_t i = 0; i < nbrs[b].size(); ++i) {
                auto e = decode_assignment(plans[b][static_cast<int64_t>(i)], nbrs[b][i], nodes, static_cast<int>(b * per + i), nb,
                                           threshold, o.crop.window);
                for (const auto& c : e) {
                    if (!passable(c)) {
                        ++st.blocked;
                        continue;
                    }
                    per_scale[s].push_back(c);
                }
            }
        }
    }
    MergeStats ms;
    auto merged = merge_scales(per_scale, nodes, model.behaviours, &ms);
    st.per_scale_candidates = ms.candidates;
    st.per_scale_kept = ms.kept;
    auto as = assemble(sam, merged);
    st.predicted = as.predicted;
    st.reverse_added = as.reverse_added;
    st.removed = as.removed;
    return st;
}

}  // namespace sam::edges
