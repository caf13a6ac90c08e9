#include "sam/train/gln_trainer.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>

#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/nn/runtime.hpp"

namespace sam::train {

namespace {

using Clock = std::chrono::steady_clock;

double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Why a sample does not fit the architecture, or "".
std::string sample_fault(const GlnSample& s, const nav::GlnArchitecture& a) {
    const auto& c = s.crop;
    if (s.frames.size() != static_cast<std::size_t>(a.frames) * static_cast<std::size_t>(a.columns))
        return "has " + std::to_string(s.frames.size()) + " frame values, expected " + std::to_string(a.frames) + " x " +
               std::to_string(a.columns);
    if (c.edges.empty()) return "has a crop without edges";
    if (c.edge_src.size() != c.edges.size() || c.edge_dst.size() != c.edges.size() ||
        c.edge_behaviour.size() != c.edges.size() || c.node_kind.size() != c.nodes.size())
        return "has crop arrays of different sizes";
    const int V = static_cast<int>(c.nodes.size());
    for (std::size_t k = 0; k < c.edges.size(); ++k) {
        if (c.edge_src[k] < 0 || c.edge_src[k] >= V || c.edge_dst[k] < 0 || c.edge_dst[k] >= V)
            return "has crop edge " + std::to_string(k) + " with an endpoint outside the crop";
        if (c.edge_behaviour[k] < 0 || c.edge_behaviour[k] >= a.behaviours)
            return "has crop edge " + std::to_string(k) + " with behaviour " + std::to_string(c.edge_behaviour[k]) +
                   " (the model has " + std::to_string(a.behaviours) + ")";
    }
    for (int kind : c.node_kind)
        if (kind < 0 || kind >= a.node_kinds) return "has a node of unknown kind " + std::to_string(kind);
    if (s.target < 0 || s.target >= static_cast<int>(c.edges.size()))
        return "has target " + std::to_string(s.target) + " outside its " + std::to_string(c.edges.size()) + " crop edges";
    if (s.near != 0 && s.near != 1) return "has near label " + std::to_string(s.near) + " (0 or 1)";
    return {};
}

void check_samples(const std::vector<GlnSample>& samples, const char* which, const nav::GlnArchitecture& a) {
    for (std::size_t i = 0; i < samples.size(); ++i)
        if (auto f = sample_fault(samples[i], a); !f.empty())
            throw std::invalid_argument(std::string(which) + " sample " + std::to_string(i) + " " + f);
}

struct LossParts {
    torch::Tensor loss;     // scalar, with graph
    double ce = 0, near = 0;
    int edge_correct = 0, near_correct = 0, graphs = 0;
};

// Per-graph softmax cross-entropy over its edges (segment max + logsumexp) plus lambda x BCE of
// the target edge's proximity logit; accuracies from the same logits.
LossParts loss_of(const GlnNetImpl::Output& out, const GlnNetImpl::Batch& b, const std::vector<const GlnSample*>& samples,
                  bool proximity, double lambda, double pos_weight) {
    const int B = b.graphs;
    std::vector<int64_t> target(static_cast<std::size_t>(B));
    std::vector<float> near(static_cast<std::size_t>(B));
    for (int i = 0; i < B; ++i) {
        target[static_cast<std::size_t>(i)] = b.edge_offset[static_cast<std::size_t>(i)] + samples[static_cast<std::size_t>(i)]->target;
        near[static_cast<std::size_t>(i)] = static_cast<float>(samples[static_cast<std::size_t>(i)]->near);
    }
    auto tidx = torch::tensor(target, torch::kLong);
    const auto& logits = out.edge_logits;
    // Segment max (a constant for the gradient) and argmax from the detached logits; plain
    // loops rather than scatter_reduce, which is beta in LibTorch 1.13 and logs a warning.
    LossParts p;
    p.graphs = B;
    const auto l = logits.detach().contiguous();
    const float* lp = l.data_ptr<float>();
    std::vector<float> seg_max(static_cast<std::size_t>(B));
    for (int i = 0; i < B; ++i) {
        const int e0 = b.edge_offset[static_cast<std::size_t>(i)], e1 = b.edge_offset[static_cast<std::size_t>(i) + 1];
        int best = e0;
        for (int e = e0 + 1; e < e1; ++e)
            if (lp[e] > lp[best]) best = e;
        seg_max[static_cast<std::size_t>(i)] = lp[best];
        p.edge_correct += best == target[static_cast<std::size_t>(i)];
    }
    auto m = torch::tensor(seg_max);
    auto shifted = logits - m.index_select(0, b.edge_graph);
    auto lse = torch::log(torch::zeros({B}).index_add(0, b.edge_graph, torch::exp(shifted))) + m;
    auto ce = (lse - logits.index_select(0, tidx)).mean();
    p.ce = ce.item<double>();
    p.loss = ce;
    if (proximity && out.near_logits.defined()) {
        auto nl = out.near_logits.index_select(0, tidx);
        // Near samples are rare (a few metres of every edge): weight them up so that "never
        // near" is not the cheapest answer.
        auto bce = torch::nn::functional::binary_cross_entropy_with_logits(
            nl, torch::tensor(near),
            torch::nn::functional::BinaryCrossEntropyWithLogitsFuncOptions().pos_weight(torch::tensor({static_cast<float>(pos_weight)})));
        p.near = bce.item<double>();
        p.loss = p.loss + lambda * bce;
        const auto n = nl.detach().contiguous();
        for (int i = 0; i < B; ++i)
            p.near_correct += (n.data_ptr<float>()[i] > 0) == (near[static_cast<std::size_t>(i)] > 0.5f);
    }
    return p;
}

void set_lr(torch::optim::Adam& opt, double lr) {
    for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
}

}  // namespace

// ---------------------------------------------------------------- options

nav::GlnArchitecture GlnTrainOptions::architecture() const {
    nav::GlnArchitecture a;
    a.frames = frames;
    a.columns = columns;
    a.max_range = max_range;
    a.feature = feature;
    a.hidden = hidden;
    a.blocks = blocks;
    a.behaviours = behaviours;
    a.proximity = proximity;
    return a;
}

std::string GlnTrainOptions::invalid() const {
    try {
        architecture().validate();
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    if (epochs < 1) return "epochs must be >= 1";
    if (batch < 1) return "batch must be >= 1";
    if (!(lr > 0)) return "lr must be > 0";
    if (!(lambda >= 0)) return "lambda must be >= 0";
    if (!(behaviour_noise_p >= 0 && behaviour_noise_p <= 1)) return "behaviour_noise_p must be in [0, 1]";
    if (behaviour_noise_p > 0 && behaviours < 2) return "behaviour noise needs at least 2 behaviours";
    if (threads < 1) return "threads must be >= 1";
    if (time_limit_s < 0) return "time_limit_s must be >= 0";
    return {};
}

// ---------------------------------------------------------------- network

GlnNetImpl::GlnNetImpl(const nav::GlnArchitecture& a) : m_arch(a) {
    a.validate();
    using torch::nn::Conv1dOptions;
    using torch::nn::LinearOptions;
    const int F = a.feature, H = a.hidden;
    m_conv1 = register_module("conv1", torch::nn::Conv1d(Conv1dOptions(a.frames, 32, 5).stride(2).padding(2)));
    m_conv2 = register_module("conv2", torch::nn::Conv1d(Conv1dOptions(32, 64, 5).stride(2).padding(2)));
    m_conv3 = register_module("conv3", torch::nn::Conv1d(Conv1dOptions(64, 64, 3).stride(2).padding(1)));
    m_fc = register_module("encoder_fc", torch::nn::Linear(64 * a.conv_lengths()[2], F));
    m_node_emb = register_module("node_embedding", torch::nn::Embedding(a.node_kinds, H));
    m_behaviour_emb = register_module("behaviour_embedding", torch::nn::Embedding(a.behaviours, H));
    auto mlp = [&](const std::string& name, int in, int out) {
        Mlp m;
        m.fc1 = register_module(name + "_fc1", torch::nn::Linear(in, H));
        m.fc2 = register_module(name + "_fc2", torch::nn::Linear(H, out));
        return m;
    };
    for (int b = 0; b < a.blocks; ++b) {
        const std::string p = "block" + std::to_string(b) + "_";
        m_edge.push_back(mlp(p + "edge", F + 3 * H, H));
        m_node.push_back(mlp(p + "node", 2 * H, H));
        if (b + 1 < a.blocks) m_global.push_back(mlp(p + "global", F + 2 * H, F));
    }
    m_edge_head = register_module("edge_head", torch::nn::Linear(H, 1));
    if (a.proximity) {
        m_near1 = register_module("near_fc1", torch::nn::Linear(H, H));
        m_near2 = register_module("near_fc2", torch::nn::Linear(H, H));
        m_near3 = register_module("near_fc3", torch::nn::Linear(H, 1));
    }
}

GlnNetImpl::Batch GlnNetImpl::make_batch(const std::vector<const GlnSample*>& samples) const {
    const auto& a = m_arch;
    Batch b;
    b.graphs = static_cast<int>(samples.size());
    const std::size_t tc = static_cast<std::size_t>(a.frames) * static_cast<std::size_t>(a.columns);
    b.frames = torch::empty({b.graphs, a.frames, a.columns});
    float* fp = b.frames.data_ptr<float>();
    std::vector<int64_t> kind, beh, src, dst, ng, eg;
    std::vector<float> nc, ec;
    b.edge_offset.push_back(0);
    int64_t node_offset = 0;
    for (int i = 0; i < b.graphs; ++i) {
        const GlnSample& s = *samples[static_cast<std::size_t>(i)];
        if (auto f = sample_fault(s, a); !f.empty()) throw std::invalid_argument("GLN sample " + f);
        nav::gln_normalise(s.frames.data(), fp + static_cast<std::size_t>(i) * tc, tc, a.max_range);
        const auto& c = s.crop;
        for (int k : c.node_kind) {
            kind.push_back(k);
            ng.push_back(i);
        }
        for (std::size_t k = 0; k < c.edges.size(); ++k) {
            beh.push_back(c.edge_behaviour[k]);
            src.push_back(node_offset + c.edge_src[k]);
            dst.push_back(node_offset + c.edge_dst[k]);
            eg.push_back(i);
        }
        node_offset += static_cast<int64_t>(c.nodes.size());
        nc.push_back(static_cast<float>(c.nodes.size()));
        ec.push_back(static_cast<float>(c.edges.size()));
        b.edge_offset.push_back(b.edge_offset.back() + static_cast<int>(c.edges.size()));
    }
    auto longs = [](const std::vector<int64_t>& v) { return torch::tensor(v, torch::kLong); };
    b.node_kind = longs(kind);
    b.behaviour = longs(beh);
    b.src = longs(src);
    b.dst = longs(dst);
    b.node_graph = longs(ng);
    b.edge_graph = longs(eg);
    b.node_count = torch::tensor(nc);
    b.edge_count = torch::tensor(ec);
    return b;
}

GlnNetImpl::Output GlnNetImpl::forward(const Batch& b) {
    auto h = torch::relu(m_conv1(b.frames));
    h = torch::relu(m_conv2(h));
    h = torch::relu(m_conv3(h));
    auto g = torch::tanh(m_fc(h.flatten(1)));
    auto v = m_node_emb(b.node_kind);
    auto e = m_behaviour_emb(b.behaviour);
    const auto V = v.size(0);
    for (int k = 0; k < m_arch.blocks; ++k) {
        auto& em = m_edge[static_cast<std::size_t>(k)];
        auto ein = torch::cat({g.index_select(0, b.edge_graph), v.index_select(0, b.src), v.index_select(0, b.dst), e}, 1);
        e = e + em.fc2(torch::relu(em.fc1(ein)));
        auto agg = torch::zeros({V, m_arch.hidden}).index_add(0, b.dst, e);
        auto& nm = m_node[static_cast<std::size_t>(k)];
        v = v + nm.fc2(torch::relu(nm.fc1(torch::cat({v, agg}, 1))));
        if (k + 1 < m_arch.blocks) {
            auto mv = torch::zeros({b.graphs, m_arch.hidden}).index_add(0, b.node_graph, v) / b.node_count.unsqueeze(1);
            auto me = torch::zeros({b.graphs, m_arch.hidden}).index_add(0, b.edge_graph, e) / b.edge_count.unsqueeze(1);
            auto& gm = m_global[static_cast<std::size_t>(k)];
            g = g + gm.fc2(torch::relu(gm.fc1(torch::cat({g, mv, me}, 1))));
        }
    }
    Output out;
    out.edge_logits = m_edge_head(e).squeeze(1);
    if (m_arch.proximity) out.near_logits = m_near3(torch::relu(m_near2(torch::relu(m_near1(e))))).squeeze(1);
    return out;
}

std::vector<nav::GlnTensor> GlnNetImpl::tensors() {
    std::map<std::string, torch::Tensor> params;
    for (const auto& p : named_parameters(true)) params[p.key()] = p.value();
    auto layout = nav::gln_layout(m_arch);
    for (auto& t : layout) {
        auto it = params.find(t.name);
        if (it == params.end()) throw std::logic_error("GLN network lacks parameter " + t.name);
        auto x = it->second.detach().to(torch::kCPU, torch::kFloat32).contiguous();
        std::vector<int> shape(x.sizes().begin(), x.sizes().end());
        if (shape != t.shape) throw std::logic_error("GLN parameter " + t.name + " has another shape than the layout");
        t.data.assign(x.data_ptr<float>(), x.data_ptr<float>() + x.numel());
        params.erase(it);
    }
    if (!params.empty()) throw std::logic_error("GLN network has a parameter outside the layout: " + params.begin()->first);
    return layout;
}

std::string serialize_gln(GlnNet& net, nlohmann::json card) {
    return nav::gln_serialize(std::move(card), net->architecture(), net->tensors());
}

// ---------------------------------------------------------------- training

GlnTrainReport train_gln(const std::vector<GlnSample>& train, const std::vector<GlnSample>& val, const GlnTrainOptions& o,
                         const std::string& out_path, bool overwrite, std::function<void(const std::string&)> progress) {
    if (auto why = o.invalid(); !why.empty()) throw std::invalid_argument("GLN training options: " + why);
    if (train.empty()) throw std::invalid_argument("GLN training needs at least one sample");
    const auto arch = o.architecture();
    check_samples(train, "training", arch);
    check_samples(val, "validation", arch);
    if (!overwrite && out_path != "-" && std::filesystem::exists(out_path))
        throw OutputExistsError(out_path);

    const auto start = Clock::now();
    auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
    nn::set_threads(o.threads);  // every operation on one thread: the same weights whatever o.threads
    torch::manual_seed(o.seed);
    GlnNet net(arch);
    torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(o.lr));
    std::mt19937_64 rng(o.seed * 0x9E3779B97F4A7C15ULL + 0x61E);

    const int n = static_cast<int>(train.size());
    const int per_epoch = (n + o.batch - 1) / o.batch;
    const int total = per_epoch * o.epochs;
    std::vector<int> order(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;

    double pos_weight = o.near_pos_weight;
    if (pos_weight <= 0) {
        std::size_t pos = 0;
        for (const auto& t : train) pos += static_cast<std::size_t>(t.near);
        pos_weight = pos == 0 ? 1.0 : std::clamp(static_cast<double>(train.size() - pos) / static_cast<double>(pos), 1.0, 20.0);
    }
    GlnTrainReport report;
    std::vector<GlnSample> noisy;  // augmented copies of one batch
    for (int epoch = 1; epoch <= o.epochs; ++epoch) {
        for (int i = n - 1; i > 0; --i)  // Fisher-Yates with our own generator: the same on every platform
            std::swap(order[static_cast<std::size_t>(i)], order[static_cast<std::size_t>(rng() % static_cast<std::uint64_t>(i + 1))]);
        net->train();
        GlnEpochStats st;
        st.epoch = epoch;
        double loss_sum = 0;
        int edge_ok = 0, near_ok = 0, seen = 0;
        for (int b0 = 0; b0 < n; b0 += o.batch) {
            const int b1 = std::min(n, b0 + o.batch);
            std::vector<const GlnSample*> batch;
            if (o.behaviour_noise_p > 0) {
                noisy.clear();
                for (int i = b0; i < b1; ++i) {
                    noisy.push_back(train[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])]);
                    if (uniform(rng) < o.behaviour_noise_p) {
                        auto& beh = noisy.back().crop.edge_behaviour;
                        const std::size_t k = rng() % beh.size();
                        const int shift = 1 + static_cast<int>(rng() % static_cast<std::uint64_t>(o.behaviours - 1));
                        beh[k] = (beh[k] + shift) % o.behaviours;
                    }
                }
                for (const auto& s : noisy) batch.push_back(&s);
            } else {
                for (int i = b0; i < b1; ++i) batch.push_back(&train[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])]);
            }
            const double lr = o.lr * (0.05 + 0.95 * 0.5 * (1 + std::cos(std::numbers::pi * report.steps / std::max(1, total))));
            set_lr(opt, lr);
            st.lr = lr;
            const auto bt = net->make_batch(batch);
            auto parts = loss_of(net->forward(bt), bt, batch, o.proximity, o.lambda, pos_weight);
            opt.zero_grad();
            parts.loss.backward();
            opt.step();
            ++report.steps;
            loss_sum += parts.loss.item<double>() * parts.graphs;
            edge_ok += parts.edge_correct;
            near_ok += parts.near_correct;
            seen += parts.graphs;
        }
        st.train_loss = loss_sum / seen;
        st.train_edge_accuracy = static_cast<double>(edge_ok) / seen;
        st.train_near_accuracy = o.proximity ? static_cast<double>(near_ok) / seen : std::nan("");

        const double nan = std::numeric_limits<double>::quiet_NaN();
        st.val_loss = st.val_edge_accuracy = st.val_near_accuracy = nan;
        if (!val.empty()) {
            net->eval();
            torch::NoGradGuard no_grad;
            double vl = 0;
            int vok = 0, vnear = 0;
            for (std::size_t b0 = 0; b0 < val.size(); b0 += static_cast<std::size_t>(o.batch)) {
                std::vector<const GlnSample*> batch;
                for (std::size_t i = b0; i < std::min(val.size(), b0 + static_cast<std::size_t>(o.batch)); ++i) batch.push_back(&val[i]);
                const auto bt = net->make_batch(batch);
                auto parts = loss_of(net->forward(bt), bt, batch, o.proximity, o.lambda, pos_weight);
                vl += parts.loss.item<double>() * parts.graphs;
                vok += parts.edge_correct;
                vnear += parts.near_correct;
            }
            const double m = static_cast<double>(val.size());
            st.val_loss = vl / m;
            st.val_edge_accuracy = vok / m;
            st.val_near_accuracy = o.proximity ? vnear / m : nan;
        }
        st.seconds = seconds();
        report.epochs.push_back(st);
        if (progress) {
            char line[256];
            std::snprintf(line, sizeof line,
                          "epoch %d/%d lr %.3g loss %.4f edge %.3f near %.3f | val loss %.4f edge %.3f near %.3f | %.1f s",
                          epoch, o.epochs, st.lr, st.train_loss, st.train_edge_accuracy, st.train_near_accuracy,
                          st.val_loss, st.val_edge_accuracy, st.val_near_accuracy, st.seconds);
            progress(line);
        }
        if (o.time_limit_s > 0 && st.seconds >= o.time_limit_s && epoch < o.epochs) {
            report.time_limited = true;
            break;
        }
    }
    net->eval();

    // No wall-clock times in the card: the same run gives the same bytes.
    nlohmann::json card = o.card_extra.is_object() ? o.card_extra : nlohmann::json::object();
    const auto last = report.last();
    auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
    card["inputs"] = {{"frames", "T x C depth ranges in metres, oldest first, columns left to right, 0 = dropout; "
                                 "with fewer than T frames the oldest is repeated"},
                      {"normalise", "min(range, max_range) / max_range; dropouts stay 0"}};
    card["outputs"] = {{"edge_logits", "one per crop edge; softmax over the crop's edges"},
                       {"near_logits", o.proximity ? "one per crop edge; sigmoid = P(near the edge's end)"
                                                   : "absent: GLN-Heu (switch when the argmax edge moves onto a new node)"}};
    card["training"] = {{"samples", {{"train", train.size()}, {"val", val.size()}}},
                        {"epochs", o.epochs},
                        {"epochs_run", static_cast<int>(report.epochs.size())},
                        {"steps", report.steps},
                        {"batch", o.batch},
                        {"optimizer", "adam, cosine decay to lr/20"},
                        {"lr", o.lr},
                        {"seed", o.seed},
                        {"threads", o.threads},
                        {"loss", o.proximity ? "softmax cross-entropy over crop edges + lambda * BCE(target edge near)"
                                             : "softmax cross-entropy over crop edges"},
                        {"lambda", o.proximity ? nlohmann::json(o.lambda) : nlohmann::json(nullptr)},
                        {"near_pos_weight", o.proximity ? nlohmann::json(pos_weight) : nlohmann::json(nullptr)},
                        {"behaviour_noise_p", o.behaviour_noise_p},
                        {"time_limit_s", o.time_limit_s},
                        {"time_limited", report.time_limited}};
    card["metrics"] = {{"train_loss", num(last.train_loss)},
                       {"train_edge_accuracy", num(last.train_edge_accuracy)},
                       {"train_near_accuracy", num(last.train_near_accuracy)},
                       {"val_loss", num(last.val_loss)},
                       {"val_edge_accuracy", num(last.val_edge_accuracy)},
                       {"val_near_accuracy", num(last.val_near_accuracy)},
                       {"note", "train metrics are running values over the last epoch (augmented samples); val uses "
                                "the given crops as they are"}};
    const std::string bytes = serialize_gln(net, card);
    io::write_all(out_path, bytes, overwrite);
    report.card = nav::Gln::parse(bytes, io::display_name(out_path, true)).card();
    report.seconds = seconds();
    return report;
}

}  // namespace sam::train
