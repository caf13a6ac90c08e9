// Training the Graph Localisation Network (SYSTEM.md section 5) in LibTorch, and its export to
// the torch-free model file that sam::nav::Gln (sam/nav/gln.hpp) reads. The network is the one
// described in gln.hpp; GlnNet below is its LibTorch form, with parameter names equal to the
// file's tensor names.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "sam/nav/crop.hpp"
#include "sam/nav/gln.hpp"

namespace sam::train {

// Training samples are made without LibTorch (by the simulator): the struct lives in nav.
using GlnSample = nav::GlnSample;

struct GlnTrainOptions {
    int frames = 10, columns = 192;
    float max_range = 3.5f;
    int feature = 64, hidden = 64, blocks = 2, behaviours = 3;
    bool proximity = true;          // false: GLN-Heu (no proximity head, no proximity loss)
    double lambda = 1.0;            // weight of the proximity loss
    double near_pos_weight = 0.0;   // BCE weight of near samples; 0 = negatives / positives, in [1, 20]
    double behaviour_noise_p = 0.0; // SLS-Aug: per sample, one random edge gets another behaviour
    int epochs = 20;
    int batch = 64;
    double lr = 1e-3;               // Adam; cosine decay to lr / 20 over the run
    std::uint64_t seed = 0;
    int threads = 1;
    double time_limit_s = 0;        // 0 = none; else training stops after the epoch that passes it
    nlohmann::json card_extra;      // merged into the card (e.g. data provenance)

    nav::GlnArchitecture architecture() const;
    // An empty string when usable, else what is wrong.
    std::string invalid() const;
};

struct GlnEpochStats {
    int epoch = 0;                       // 1-based
    double lr = 0;
    double train_loss = 0;               // mean over the epoch's batches (augmented samples)
    double train_edge_accuracy = 0;      // argmax == target, during the epoch
    double train_near_accuracy = 0;      // target edge's proximity logit sign == near
    double val_loss = 0;                 // NaN when there is no validation sample
    double val_edge_accuracy = 0;
    double val_near_accuracy = 0;
    double seconds = 0;                  // since the start
};

struct GlnTrainReport {
    std::vector<GlnEpochStats> epochs;
    int steps = 0;
    bool time_limited = false;           // stopped by time_limit_s before options.epochs
    double seconds = 0;
    nlohmann::json card;                 // as written
    GlnEpochStats last() const { return epochs.empty() ? GlnEpochStats{} : epochs.back(); }
};

// The network in LibTorch. Parameters are named as the file's tensors (nav::gln_layout).
class GlnNetImpl : public torch::nn::Module {
public:
    explicit GlnNetImpl(const nav::GlnArchitecture& arch);

    // A batch of crops: nodes and edges concatenated, edge endpoints offset into the batch's
    // nodes; graph index of every node and edge.
    struct Batch {
        torch::Tensor frames;       // (B, T, C), normalised
        torch::Tensor node_kind;    // (V) long
        torch::Tensor behaviour;    // (E) long
        torch::Tensor src, dst;     // (E) long, into the batch's nodes
        torch::Tensor node_graph;   // (V) long
        torch::Tensor edge_graph;   // (E) long
        torch::Tensor node_count;   // (B) float
        torch::Tensor edge_count;   // (B) float
        std::vector<int> edge_offset;  // B + 1 offsets into the batch's edges
        int graphs = 0;
    };
    // Throws std::invalid_argument when a sample does not fit the architecture.
    Batch make_batch(const std::vector<const GlnSample*>& samples) const;

    struct Output {
        torch::Tensor edge_logits;  // (E)
        torch::Tensor near_logits;  // (E); undefined without the proximity head
    };
    Output forward(const Batch& batch);

    const nav::GlnArchitecture& architecture() const { return m_arch; }

    // The tensors in file order (nav::gln_layout), copied to float32.
    std::vector<nav::GlnTensor> tensors();

private:
    struct Mlp {
        torch::nn::Linear fc1{nullptr}, fc2{nullptr};
    };
    nav::GlnArchitecture m_arch;
    torch::nn::Conv1d m_conv1{nullptr}, m_conv2{nullptr}, m_conv3{nullptr};
    torch::nn::Linear m_fc{nullptr};
    torch::nn::Embedding m_node_emb{nullptr}, m_behaviour_emb{nullptr};
    std::vector<Mlp> m_edge, m_node, m_global;
    torch::nn::Linear m_edge_head{nullptr}, m_near1{nullptr}, m_near2{nullptr}, m_near3{nullptr};
};
TORCH_MODULE(GlnNet);

// The model-file bytes of a network with a card (model_type, architecture, weights fields are
// set by nav::gln_serialize).
std::string serialize_gln(GlnNet& net, nlohmann::json card);

// Validates the samples (std::invalid_argument naming the sample), trains (seeded: the same
// samples, options and seed give the same file, byte for byte, on one thread and without a
// time limit), writes the model file atomically (an existing out_path is replaced only with
// overwrite: sam::IoError before training otherwise) and returns the per-epoch metrics.
// progress receives one line per epoch. Nothing is printed.
GlnTrainReport train_gln(const std::vector<GlnSample>& train, const std::vector<GlnSample>& val,
                         const GlnTrainOptions& options, const std::string& out_path, bool overwrite,
                         std::function<void(const std::string&)> progress = {});

}  // namespace sam::train
