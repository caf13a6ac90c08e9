// The Graph Localisation Network at inference time, without LibTorch (SYSTEM.md section 5):
// scores every edge of a SAM crop from the last T depth frames, and (when trained with it)
// gives each edge a changepoint-proximity logit. Trained by sam::train::train_gln
// (sam/train/gln_trainer.hpp), which writes the file through gln_serialize below, so that the
// weights format is defined in this one place.
//
// Network (architecture A = the card's "architecture"; T frames, C columns, F feature, H hidden,
// N behaviours, K node kinds):
//   x      = frames (T x C, oldest first), each range normalised to min(r, max_range) / max_range,
//            dropouts (0, negative, non-finite) stay 0; T channels over C columns.
//   encoder: conv1 T->32 k5 s2 p2, ReLU; conv2 32->64 k5 s2 p2, ReLU; conv3 64->64 k3 s2 p1, ReLU;
//            flatten (channel-major, as LibTorch's (64, L3) flatten); encoder_fc -> F; tanh = g.
//   v_n    = node_embedding[kind_n] (H);  e_k = behaviour_embedding[behaviour_k] (H).
//   block b (b = 0..blocks-1), all MLPs Linear -> ReLU -> Linear, residual:
//     e_k += edge_fc2(relu(edge_fc1([g, v_src(k), v_dst(k), e_k])))
//     v_n += node_fc2(relu(node_fc1([v_n, sum of e_k over edges k with dst(k) = n])))
//     g   += global_fc2(relu(global_fc1([g, mean_n v_n, mean_k e_k])))    (not in the last block:
//            nothing reads it, so it would be an untrained parameter set)
//   edge logit k = edge_head(e_k) (softmax over the crop's edges);
//   near logit k = near_fc3(relu(near_fc2(relu(near_fc1(e_k)))))  (only when A.proximity).
//
// File: the project's model-file layout (sam/nn/model_file.hpp): "SAM-MODEL 1\n", the card
// length as a decimal line, the JSON card, "\n", then the weights section. The card has
// "format": "sam-model", "format_version": 1, "model_type": "gln", "architecture",
// "weights_format": "raw-f32-le", "weights_bytes" (size of the weights section) and
// "weights_fnv1a64" (FNV-1a 64-bit hash of the weights section, 16 lower-case hex digits).
// Weights section ("raw-f32-le", version 1), all integers unsigned 32-bit little-endian:
//   "GLNW" | version (1) | tensor count | per tensor, in the order of gln_layout():
//   name length | name (ASCII) | rank | dims (rank values) | prod(dims) float32 little-endian
// and nothing after the last tensor. Tensor names and shapes (LibTorch's conventions:
// Linear weight [out, in], Conv1d weight [out, in, k], Embedding weight [num, dim]) are those
// of gln_layout(); a reader rejects any other name, order or shape.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sam/nav/crop.hpp"
#include "sam/nav/frame.hpp"

namespace sam::nav {

inline constexpr const char* gln_model_type = "gln";
inline constexpr const char* gln_weights_format = "raw-f32-le";

struct GlnArchitecture {
    int frames = 10;        // T
    int columns = 192;      // C
    float max_range = 3.5f; // metres
    int feature = 64;       // F
    int hidden = 64;        // H
    int blocks = 2;
    int behaviours = 3;     // N
    int node_kinds = 2;     // 0 changepoint, 1 destination
    bool proximity = true;  // changepoint-proximity head present

    // Throws std::invalid_argument naming the bad field (sizes < 1, columns too few for the
    // encoder, max_range <= 0).
    void validate() const;
    // Length of each conv stage's output for `columns` inputs (conv1, conv2, conv3).
    std::vector<int> conv_lengths() const;
    nlohmann::json to_json() const;
    // Throws FormatError(name, ...) when a field is missing, of the wrong type or invalid.
    static GlnArchitecture from_json(const nlohmann::json& j, const std::string& name);
    friend bool operator==(const GlnArchitecture&, const GlnArchitecture&) = default;
};

// One tensor of the weights table: name, shape, data (row-major, LibTorch's layout).
struct GlnTensor {
    std::string name;
    std::vector<int> shape;
    std::vector<float> data;
    std::size_t numel() const;
};

// The tensors of a GLN of this architecture, in file order, with empty data.
std::vector<GlnTensor> gln_layout(const GlnArchitecture& arch);

// A whole model file: `card` (any content; "format", "format_version", "model_type",
// "architecture", "weights_format", "weights_bytes", "weights_fnv1a64" are set here) and
// tensors, which must match gln_layout(arch) in names, order, shapes and sizes
// (std::invalid_argument otherwise).
std::string gln_serialize(nlohmann::json card, const GlnArchitecture& arch, const std::vector<GlnTensor>& tensors);

// FNV-1a 64-bit hash as 16 lower-case hex digits.
std::string fnv1a64_hex(const std::string& bytes);

// The network input normalisation: out[i] = min(in[i], max_range) / max_range for finite
// in[i] > 0, else 0. Used by the trainer too, so both sides see the same numbers.
void gln_normalise(const float* in, float* out, std::size_t n, float max_range);

// The last `frames` frames of `recent` (oldest first) stacked as frames x columns metres,
// oldest first; when fewer are available, the oldest is repeated in front. Throws
// std::invalid_argument when recent is empty or a frame's depth has another column count.
std::vector<float> stack_frames(const std::vector<Frame>& recent, int frames, int columns);

// One training sample of the GLN (made by the simulator, sam/sim/collect.hpp; trained on by
// sam/train/gln_trainer.hpp).
struct GlnSample {
    std::vector<float> frames;  // T*C, oldest first, metres (0 = dropout)
    Crop crop;
    int target = -1;            // index into crop.edges
    int near = 0;               // 1 when the robot is near the target edge's end
};

class Gln {
public:
    // Throws IoError when unreadable, FormatError naming the file and the fault when it is not
    // a sam model, not a "gln", truncated, has a checksum mismatch, another weights format or
    // tensors of other names or shapes than the card's architecture implies.
    static Gln load(const std::string& path);
    static Gln parse(const std::string& bytes, const std::string& name);

    const nlohmann::json& card() const { return m_card; }
    const GlnArchitecture& architecture() const { return m_arch; }
    int frames() const { return m_arch.frames; }
    int columns() const { return m_arch.columns; }
    float max_range() const { return m_arch.max_range; }
    bool has_proximity() const { return m_arch.proximity; }

    struct Scores {
        std::vector<float> edge_logits;  // one per crop edge
        std::vector<float> near_logits;  // one per crop edge; empty without the proximity head
    };
    // Scores the crop's edges from frames (T x C metres, oldest first). Throws
    // std::invalid_argument when frames has another size, the crop has no edge, or its
    // arrays disagree in size, index out of range, or hold a behaviour or node kind the model
    // does not know. Deterministic. Reuses internal scratch buffers: calls on one Gln object
    // must not run concurrently (copy the Gln for another thread).
    Scores score(const std::vector<float>& frames, const Crop& crop) const;
    void score(const std::vector<float>& frames, const Crop& crop, Scores& out) const;

private:
    Gln() = default;  // only load/parse make one: a Gln always has weights

    struct Linear {
        int in = 0, out = 0;
        std::vector<float> wt;  // transposed: [in][out], so that y += x[i] * row i vectorises
        std::vector<float> b;
    };
    struct Conv {
        int in = 0, out = 0, k = 0, stride = 2, pad = 0, length_in = 0, length_out = 0;
        Linear lin;  // over the gathered patch [in][k]
    };
    struct Block {
        Linear edge_g, edge_s, edge_d, edge_e;  // edge_fc1 split by input part; bias in edge_g
        Linear edge2, node1, node2, global1, global2;
        bool has_global = false;
    };

    nlohmann::json m_card;
    GlnArchitecture m_arch;
    Conv m_conv[3];
    Linear m_fc;
    std::vector<float> m_node_emb, m_behaviour_emb;  // [kinds][H], [N][H]
    std::vector<Block> m_blocks;
    Linear m_edge_head, m_near1, m_near2, m_near3;

    struct Scratch {
        std::vector<float> x, a, b, patch, flat, g, g2, gcat, gg;
        std::vector<float> v, e, ps, pd, h, agg, ncat, tmp;
    };
    mutable Scratch m_s;

    static void affine(const Linear& l, const float* x, float* y, bool add_bias = true);
    void conv(const Conv& c, const float* in, float* out) const;
};

}  // namespace sam::nav
