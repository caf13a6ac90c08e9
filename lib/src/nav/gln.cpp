#include "sam/nav/gln.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/io/model_card.hpp"

namespace sam::nav {

namespace {

// Encoder channel counts and kernels (fixed; the card's architecture sets T, C, F, H).
constexpr int conv_channels[3] = {32, 64, 64};
constexpr int conv_kernel[3] = {5, 5, 3};
constexpr int conv_stride = 2;

const std::string table_magic = "GLNW";
constexpr std::uint32_t table_version = 1;

// Four floats: one SSE register on any x86-64 (NEON on ARM), lowered by GCC and Clang without
// -march flags. Loads and stores go through memcpy, so no alignment is assumed.
using v4 = float __attribute__((vector_size(16)));
inline v4 load4(const float* p) {
    v4 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
inline void store4(float* p, v4 v) { std::memcpy(p, &v, sizeof v); }

void put_u32(std::string& out, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

std::string shape_text(const std::vector<int>& s) {
    std::string t = "[";
    for (std::size_t i = 0; i < s.size(); ++i) t += (i ? "," : "") + std::to_string(s[i]);
    return t + "]";
}

int get_int(const nlohmann::json& j, const char* key, const std::string& name) {
    if (!j.contains(key) || !j[key].is_number_integer())
        throw FormatError(name, 3, std::string("GLN architecture lacks integer '") + key + "'");
    return j[key].get<int>();
}

// Reads the little-endian weights table, with bounds checks.
class Reader {
public:
    Reader(const std::string& bytes, std::size_t begin, const std::string& name)
        : m_bytes(bytes), m_pos(begin), m_name(name) {}
    void need(std::size_t n) const {
        if (m_bytes.size() - m_pos < n) throw FormatError(m_name, 0, "truncated GLN weights table");
    }
    std::uint32_t u32() {
        need(4);
        std::uint32_t v = 0;
        for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(m_bytes[m_pos + i])) << (8 * i);
        m_pos += 4;
        return v;
    }
    std::string str(std::size_t n) {
        need(n);
        std::string s = m_bytes.substr(m_pos, n);
        m_pos += n;
        return s;
    }
    void floats(float* out, std::size_t n) {
        if (n > (m_bytes.size() - m_pos) / 4) throw FormatError(m_name, 0, "truncated GLN weights table");
        if constexpr (std::endian::native == std::endian::little) {
            std::memcpy(out, m_bytes.data() + m_pos, 4 * n);
            m_pos += 4 * n;
        } else {
            for (std::size_t i = 0; i < n; ++i) out[i] = std::bit_cast<float>(u32());
        }
    }
    bool at_end() const { return m_pos == m_bytes.size(); }

private:
    const std::string& m_bytes;
    std::size_t m_pos;
    const std::string& m_name;
};

}  // namespace

// ---------------------------------------------------------------- architecture and format

void GlnArchitecture::validate() const {
    auto positive = [](int v, const char* what) {
        if (v < 1) throw std::invalid_argument(std::string("GLN ") + what + " must be >= 1, is " + std::to_string(v));
    };
    positive(frames, "frames");
    positive(columns, "columns");
    positive(feature, "feature");
    positive(hidden, "hidden");
    positive(blocks, "blocks");
    positive(behaviours, "behaviours");
    positive(node_kinds, "node_kinds");
    if (!(max_range > 0) || !std::isfinite(max_range)) throw std::invalid_argument("GLN max_range must be > 0");
    if (frames > 4096 || columns > 65536 || feature > 8192 || hidden > 8192 || blocks > 64 || behaviours > 4096 ||
        node_kinds > 4096)
        throw std::invalid_argument("GLN architecture sizes are implausibly large");
}

std::vector<int> GlnArchitecture::conv_lengths() const {
    std::vector<int> out;
    int l = columns;
    for (int i = 0; i < 3; ++i) {
        const int pad = conv_kernel[i] / 2;
        l = (l + 2 * pad - conv_kernel[i]) / conv_stride + 1;
        out.push_back(l);
    }
    return out;
}

nlohmann::json GlnArchitecture::to_json() const {
    return {{"frames", frames},         {"columns", columns},   {"max_range", max_range},
            {"feature", feature},       {"hidden", hidden},     {"blocks", blocks},
            {"behaviours", behaviours}, {"node_kinds", node_kinds}, {"proximity", proximity},
            {"encoder", "conv1d 32k5s2p2, 64k5s2p2, 64k3s2p1, relu, linear, tanh"},
            {"graph_block", "residual edge/node/global MLPs (linear-relu-linear), no norm"}};
}

GlnArchitecture GlnArchitecture::from_json(const nlohmann::json& j, const std::string& name) {
    if (!j.is_object()) throw FormatError(name, 3, "GLN card lacks an 'architecture' object");
    GlnArchitecture a;
    a.frames = get_int(j, "frames", name);
    a.columns = get_int(j, "columns", name);
    a.feature = get_int(j, "feature", name);
    a.hidden = get_int(j, "hidden", name);
    a.blocks = get_int(j, "blocks", name);
    a.behaviours = get_int(j, "behaviours", name);
    a.node_kinds = get_int(j, "node_kinds", name);
    if (!j.contains("max_range") || !j["max_range"].is_number())
        throw FormatError(name, 3, "GLN architecture lacks number 'max_range'");
    a.max_range = j["max_range"].get<float>();
    if (!j.contains("proximity") || !j["proximity"].is_boolean())
        throw FormatError(name, 3, "GLN architecture lacks boolean 'proximity'");
    a.proximity = j["proximity"].get<bool>();
    try {
        a.validate();
    } catch (const std::invalid_argument& e) {
        throw FormatError(name, 3, e.what());
    }
    return a;
}

std::size_t GlnTensor::numel() const {
    std::size_t n = 1;
    for (int d : shape) n *= static_cast<std::size_t>(d);
    return n;
}

std::vector<GlnTensor> gln_layout(const GlnArchitecture& a) {
    a.validate();
    std::vector<GlnTensor> out;
    auto add = [&](std::string name, std::vector<int> shape) { out.push_back({std::move(name), std::move(shape), {}}); };
    auto linear = [&](const std::string& name, int in, int o) {
        add(name + ".weight", {o, in});
        add(name + ".bias", {o});
    };
    int in = a.frames;
    for (int i = 0; i < 3; ++i) {
        const std::string n = "conv" + std::to_string(i + 1);
        add(n + ".weight", {conv_channels[i], in, conv_kernel[i]});
        add(n + ".bias", {conv_channels[i]});
        in = conv_channels[i];
    }
    linear("encoder_fc", conv_channels[2] * a.conv_lengths()[2], a.feature);
    add("node_embedding.weight", {a.node_kinds, a.hidden});
    add("behaviour_embedding.weight", {a.behaviours, a.hidden});
    const int F = a.feature, H = a.hidden;
    for (int b = 0; b < a.blocks; ++b) {
        const std::string p = "block" + std::to_string(b) + "_";
        linear(p + "edge_fc1", F + 3 * H, H);
        linear(p + "edge_fc2", H, H);
        linear(p + "node_fc1", 2 * H, H);
        linear(p + "node_fc2", H, H);
        if (b + 1 < a.blocks) {
            linear(p + "global_fc1", F + 2 * H, H);
            linear(p + "global_fc2", H, F);
        }
    }
    linear("edge_head", H, 1);
    if (a.proximity) {
        linear("near_fc1", H, H);
        linear("near_fc2", H, H);
        linear("near_fc3", H, 1);
    }
    return out;
}

std::string fnv1a64_hex(const std::string& bytes) { return io::fnv1a64_hex(bytes); }

std::string gln_serialize(nlohmann::json card, const GlnArchitecture& arch, const std::vector<GlnTensor>& tensors) {
    const auto layout = gln_layout(arch);
    if (tensors.size() != layout.size())
        throw std::invalid_argument("GLN weights: " + std::to_string(tensors.size()) + " tensors, the architecture has " +
                                    std::to_string(layout.size()));
    std::string w = table_magic;
    put_u32(w, table_version);
    put_u32(w, static_cast<std::uint32_t>(tensors.size()));
    for (std::size_t i = 0; i < tensors.size(); ++i) {
        const auto& t = tensors[i];
        if (t.name != layout[i].name || t.shape != layout[i].shape)
            throw std::invalid_argument("GLN weights: tensor " + std::to_string(i) + " is '" + t.name + "' " +
                                        shape_text(t.shape) + ", expected '" + layout[i].name + "' " +
                                        shape_text(layout[i].shape));
        if (t.data.size() != t.numel())
            throw std::invalid_argument("GLN weights: tensor '" + t.name + "' has " + std::to_string(t.data.size()) +
                                        " values, its shape " + std::to_string(t.numel()));
        put_u32(w, static_cast<std::uint32_t>(t.name.size()));
        w += t.name;
        put_u32(w, static_cast<std::uint32_t>(t.shape.size()));
        for (int d : t.shape) put_u32(w, static_cast<std::uint32_t>(d));
        for (float f : t.data) put_u32(w, std::bit_cast<std::uint32_t>(f));
    }
    card["model_type"] = gln_model_type;
    card["architecture"] = arch.to_json();
    card["weights_format"] = gln_weights_format;
    card["weights_bytes"] = w.size();
    card["weights_fnv1a64"] = fnv1a64_hex(w);
    return io::model_file_header(std::move(card)) + w;
}

void gln_normalise(const float* in, float* out, std::size_t n, float max_range) {
    const float inv = 1.0f / max_range;
    for (std::size_t i = 0; i < n; ++i) {
        const float r = in[i];
        out[i] = (std::isfinite(r) && r > 0) ? std::min(r, max_range) * inv : 0.0f;
    }
}

std::vector<float> stack_frames(const std::vector<Frame>& recent, int frames, int columns) {
    if (recent.empty()) throw std::invalid_argument("stack_frames: no frame yet");
    if (frames < 1 || columns < 1) throw std::invalid_argument("stack_frames: frames and columns must be >= 1");
    std::vector<float> out;
    out.reserve(static_cast<std::size_t>(frames) * static_cast<std::size_t>(columns));
    const int have = static_cast<int>(recent.size());
    const int first = std::max(0, have - frames);
    for (int t = 0; t < frames; ++t) {
        // Slot t of the window; slots before the oldest available frame repeat it.
        const int k = std::max(first, have - frames + t);
        const auto& d = recent[static_cast<std::size_t>(k)].depth;
        if (static_cast<int>(d.size()) != columns)
            throw std::invalid_argument("stack_frames: frame has " + std::to_string(d.size()) + " columns, the model " +
                                        std::to_string(columns));
        out.insert(out.end(), d.begin(), d.end());
    }
    return out;
}

// ---------------------------------------------------------------- loading

Gln Gln::load(const std::string& path) { return parse(io::read_all(path), io::display_name(path)); }

Gln Gln::parse(const std::string& bytes, const std::string& name) {
    auto env = io::parse_model_envelope(bytes, name, gln_model_type);
    Gln g;
    g.m_card = std::move(env.card);
    const auto& card = g.m_card;
    const std::string wf = io::card_string(card, "weights_format");
    if (wf != gln_weights_format)
        throw FormatError(name, 3, "GLN weights format is '" + wf + "', this build reads '" + gln_weights_format + "'");
    g.m_arch = GlnArchitecture::from_json(card.value("architecture", nlohmann::json()), name);

    const std::size_t begin = env.weights_offset;
    const std::size_t have = bytes.size() - begin;
    if (!card.contains("weights_bytes") || !card["weights_bytes"].is_number_unsigned() ||
        !card.contains("weights_fnv1a64") || !card["weights_fnv1a64"].is_string())
        throw FormatError(name, 3, "GLN card lacks 'weights_bytes' or 'weights_fnv1a64'");
    const auto want = card["weights_bytes"].get<std::uint64_t>();
    if (have < want)
        throw FormatError(name, 0, "truncated GLN weights (" + std::to_string(have) + " of " + std::to_string(want) + " bytes)");
    if (have > want)
        throw FormatError(name, 0, "GLN weights section has " + std::to_string(have - want) + " bytes more than the card says");
    if (fnv1a64_hex(bytes.substr(begin)) != card["weights_fnv1a64"].get<std::string>())
        throw FormatError(name, 0, "GLN weights checksum mismatch (the file is damaged)");

    Reader r(bytes, begin, name);
    if (r.str(4) != table_magic) throw FormatError(name, 0, "GLN weights table lacks its 'GLNW' magic");
    if (const auto v = r.u32(); v != table_version)
        throw FormatError(name, 0, "GLN weights table version " + std::to_string(v) + ", this build reads " +
                                       std::to_string(table_version));
    auto layout = gln_layout(g.m_arch);
    if (const auto n = r.u32(); n != layout.size())
        throw FormatError(name, 0, "GLN weights table has " + std::to_string(n) + " tensors, the architecture " +
                                       std::to_string(layout.size()));
    for (auto& t : layout) {
        const auto len = r.u32();
        if (len > 256) throw FormatError(name, 0, "GLN weights table: implausible tensor name length");
        const std::string tname = r.str(len);
        const auto rank = r.u32();
        if (rank > 8) throw FormatError(name, 0, "GLN weights table: tensor '" + tname + "' has implausible rank");
        std::vector<int> shape;
        for (std::uint32_t i = 0; i < rank; ++i) shape.push_back(static_cast<int>(r.u32()));
        if (tname != t.name || shape != t.shape)
            throw FormatError(name, 0, "GLN weights table: tensor '" + tname + "' " + shape_text(shape) + " where the architecture has '" +
                                           t.name + "' " + shape_text(t.shape) + " (shape mismatch)");
        t.data.resize(t.numel());
        r.floats(t.data.data(), t.data.size());
    }
    if (!r.at_end()) throw FormatError(name, 0, "GLN weights table has trailing bytes");

    // Runtime layout: every Linear transposed to [in][out].
    std::size_t next = 0;
    auto take = [&]() -> const GlnTensor& { return layout[next++]; };
    // Columns [c0, c0 + cols) of a [out, in] weight as a Linear; with bias when given.
    auto linear_part = [](const GlnTensor& w, const GlnTensor* bias, int c0, int cols) {
        Linear l;
        const int out = w.shape[0], in = w.shape[1];
        l.in = cols;
        l.out = out;
        l.wt.resize(static_cast<std::size_t>(cols) * static_cast<std::size_t>(out));
        for (int o = 0; o < out; ++o)
            for (int i = 0; i < cols; ++i)
                l.wt[static_cast<std::size_t>(i) * out + o] = w.data[static_cast<std::size_t>(o) * in + c0 + i];
        if (bias) l.b = bias->data;
        return l;
    };
    auto linear = [&]() {
        const auto& w = take();
        const auto& b = take();
        return linear_part(w, &b, 0, w.shape[1]);
    };
    const auto lengths = g.m_arch.conv_lengths();
    int length_in = g.m_arch.columns, in = g.m_arch.frames;
    for (int i = 0; i < 3; ++i) {
        const auto& w = take();
        const auto& b = take();
        Conv& c = g.m_conv[i];
        c.in = in;
        c.out = conv_channels[i];
        c.k = conv_kernel[i];
        c.stride = conv_stride;
        c.pad = conv_kernel[i] / 2;
        c.length_in = length_in;
        c.length_out = lengths[static_cast<std::size_t>(i)];
        // [out][in][k] is [out][in * k]: one Linear over the gathered patch.
        GlnTensor flat{w.name, {c.out, c.in * c.k}, w.data};
        c.lin = linear_part(flat, &b, 0, c.in * c.k);
        in = c.out;
        length_in = c.length_out;
    }
    g.m_fc = linear();
    g.m_node_emb = take().data;
    g.m_behaviour_emb = take().data;
    const int F = g.m_arch.feature, H = g.m_arch.hidden;
    for (int b = 0; b < g.m_arch.blocks; ++b) {
        Block k;
        const auto& w1 = take();
        const auto& b1 = take();
        k.edge_g = linear_part(w1, &b1, 0, F);
        k.edge_s = linear_part(w1, nullptr, F, H);
        k.edge_d = linear_part(w1, nullptr, F + H, H);
        k.edge_e = linear_part(w1, nullptr, F + 2 * H, H);
        k.edge2 = linear();
        k.node1 = linear();
        k.node2 = linear();
        k.has_global = b + 1 < g.m_arch.blocks;
        if (k.has_global) {
            k.global1 = linear();
            k.global2 = linear();
        }
        g.m_blocks.push_back(std::move(k));
    }
    g.m_edge_head = linear();
    if (g.m_arch.proximity) {
        g.m_near1 = linear();
        g.m_near2 = linear();
        g.m_near3 = linear();
    }
    return g;
}

// ---------------------------------------------------------------- inference

// y = b + W x over a transposed weight; outputs in blocks of 16 (four v4 accumulators) so that
// each input broadcasts once per block. Inputs that are 0 (ReLU) are skipped.
void Gln::affine(const Linear& l, const float* x, float* y, bool add_bias) {
    const int n = l.out, in = l.in;
    const float* w = l.wt.data();
    const bool bias = add_bias && !l.b.empty();
    int o = 0;
    for (; o + 16 <= n; o += 16) {
        v4 a0 = bias ? load4(&l.b[o]) : v4{}, a1 = bias ? load4(&l.b[o + 4]) : v4{};
        v4 a2 = bias ? load4(&l.b[o + 8]) : v4{}, a3 = bias ? load4(&l.b[o + 12]) : v4{};
        const float* wp = w + o;
        for (int i = 0; i < in; ++i, wp += n) {
            const float xi = x[i];
            if (xi == 0.0f) continue;
            a0 += xi * load4(wp);
            a1 += xi * load4(wp + 4);
            a2 += xi * load4(wp + 8);
            a3 += xi * load4(wp + 12);
        }
        store4(y + o, a0);
        store4(y + o + 4, a1);
        store4(y + o + 8, a2);
        store4(y + o + 12, a3);
    }
    for (; o + 4 <= n; o += 4) {
        v4 a0 = bias ? load4(&l.b[o]) : v4{};
        const float* wp = w + o;
        for (int i = 0; i < in; ++i, wp += n)
            if (x[i] != 0.0f) a0 += x[i] * load4(wp);
        store4(y + o, a0);
    }
    for (; o < n; ++o) {
        float a = bias ? l.b[o] : 0.0f;
        for (int i = 0; i < in; ++i) a += x[i] * w[static_cast<std::size_t>(i) * n + o];
        y[o] = a;
    }
}

// in: conv1 takes [in][length] (channel-major, the frames); later convs take position-major
// [length][in] (what this writes). out: position-major [length_out][out], after ReLU.
void Gln::conv(const Conv& c, const float* in, float* out) const {
    const bool channel_major = &c == &m_conv[0];
    auto& patch = m_s.patch;
    patch.resize(static_cast<std::size_t>(c.in) * c.k);
    for (int l = 0; l < c.length_out; ++l) {
        for (int j = 0; j < c.k; ++j) {
            const int p = l * c.stride - c.pad + j;
            const bool inside = p >= 0 && p < c.length_in;
            for (int ch = 0; ch < c.in; ++ch)
                patch[static_cast<std::size_t>(ch) * c.k + j] =
                    !inside ? 0.0f
                            : (channel_major ? in[static_cast<std::size_t>(ch) * c.length_in + p]
                                             : in[static_cast<std::size_t>(p) * c.in + ch]);
        }
        float* y = out + static_cast<std::size_t>(l) * c.out;
        affine(c.lin, patch.data(), y);
        for (int o = 0; o < c.out; ++o) y[o] = std::max(y[o], 0.0f);
    }
}

Gln::Scores Gln::score(const std::vector<float>& frames, const Crop& crop) const {
    Scores s;
    score(frames, crop, s);
    return s;
}

void Gln::score(const std::vector<float>& frames, const Crop& crop, Scores& result) const {
    const auto& a = m_arch;
    const std::size_t tc = static_cast<std::size_t>(a.frames) * static_cast<std::size_t>(a.columns);
    if (frames.size() != tc)
        throw std::invalid_argument("GLN input has " + std::to_string(frames.size()) + " values, the model takes " +
                                    std::to_string(a.frames) + " x " + std::to_string(a.columns));
    const int E = static_cast<int>(crop.edges.size()), V = static_cast<int>(crop.nodes.size());
    if (E == 0) throw std::invalid_argument("GLN crop has no edge");
    if (crop.edge_src.size() != crop.edges.size() || crop.edge_dst.size() != crop.edges.size() ||
        crop.edge_behaviour.size() != crop.edges.size() || crop.node_kind.size() != crop.nodes.size())
        throw std::invalid_argument("GLN crop arrays disagree in size");
    for (int k = 0; k < E; ++k) {
        const auto u = static_cast<std::size_t>(k);
        if (crop.edge_src[u] < 0 || crop.edge_src[u] >= V || crop.edge_dst[u] < 0 || crop.edge_dst[u] >= V)
            throw std::invalid_argument("GLN crop edge " + std::to_string(k) + " has an endpoint outside the crop");
        if (crop.edge_behaviour[u] < 0 || crop.edge_behaviour[u] >= a.behaviours)
            throw std::invalid_argument("GLN crop edge " + std::to_string(k) + " has behaviour " +
                                        std::to_string(crop.edge_behaviour[u]) + ", the model knows " +
                                        std::to_string(a.behaviours));
    }
    for (int n = 0; n < V; ++n)
        if (crop.node_kind[static_cast<std::size_t>(n)] < 0 || crop.node_kind[static_cast<std::size_t>(n)] >= a.node_kinds)
            throw std::invalid_argument("GLN crop node " + std::to_string(n) + " has an unknown node kind");

    auto& s = m_s;
    const int F = a.feature, H = a.hidden;
    const auto uH = static_cast<std::size_t>(H);

    // Encoder.
    s.x.resize(tc);
    gln_normalise(frames.data(), s.x.data(), tc, a.max_range);
    std::size_t biggest = 0;
    for (const auto& c : m_conv) biggest = std::max(biggest, static_cast<std::size_t>(c.length_out) * c.out);
    s.a.resize(biggest);
    s.b.resize(biggest);
    conv(m_conv[0], s.x.data(), s.a.data());
    conv(m_conv[1], s.a.data(), s.b.data());
    conv(m_conv[2], s.b.data(), s.a.data());
    const int L3 = m_conv[2].length_out, C3 = m_conv[2].out;
    s.flat.resize(static_cast<std::size_t>(L3) * C3);
    for (int l = 0; l < L3; ++l)
        for (int c = 0; c < C3; ++c)
            s.flat[static_cast<std::size_t>(c) * L3 + l] = s.a[static_cast<std::size_t>(l) * C3 + c];
    s.g.resize(static_cast<std::size_t>(F));
    affine(m_fc, s.flat.data(), s.g.data());
    for (auto& v : s.g) v = std::tanh(v);

    // Graph.
    s.v.resize(static_cast<std::size_t>(V) * uH);
    s.e.resize(static_cast<std::size_t>(E) * uH);
    for (int n = 0; n < V; ++n)
        std::copy_n(m_node_emb.data() + static_cast<std::size_t>(crop.node_kind[static_cast<std::size_t>(n)]) * uH, H,
                    s.v.data() + static_cast<std::size_t>(n) * uH);
    for (int k = 0; k < E; ++k)
        std::copy_n(m_behaviour_emb.data() + static_cast<std::size_t>(crop.edge_behaviour[static_cast<std::size_t>(k)]) * uH, H,
                    s.e.data() + static_cast<std::size_t>(k) * uH);
    s.ps.resize(s.v.size());
    s.pd.resize(s.v.size());
    s.agg.resize(s.v.size());
    s.gg.resize(uH);
    s.h.resize(uH);
    s.tmp.resize(std::max(uH, static_cast<std::size_t>(F)));
    s.ncat.resize(2 * uH);
    s.gcat.resize(static_cast<std::size_t>(F) + 2 * uH);
    for (const auto& blk : m_blocks) {
        // Edge update: edge_fc1 on [g, v_src, v_dst, e] = W_g g + b + W_s v_src + W_d v_dst + W_e e,
        // with the node parts computed once per node rather than once per edge.
        affine(blk.edge_g, s.g.data(), s.gg.data());
        for (int n = 0; n < V; ++n) {
            affine(blk.edge_s, s.v.data() + n * uH, s.ps.data() + n * uH);
            affine(blk.edge_d, s.v.data() + n * uH, s.pd.data() + n * uH);
        }
        for (int k = 0; k < E; ++k) {
            float* e = s.e.data() + k * uH;
            const float* ps = s.ps.data() + static_cast<std::size_t>(crop.edge_src[static_cast<std::size_t>(k)]) * uH;
            const float* pd = s.pd.data() + static_cast<std::size_t>(crop.edge_dst[static_cast<std::size_t>(k)]) * uH;
            affine(blk.edge_e, e, s.h.data());
            for (int i = 0; i < H; ++i) s.h[i] = std::max(s.gg[i] + ps[i] + pd[i] + s.h[i], 0.0f);
            affine(blk.edge2, s.h.data(), s.tmp.data());
            for (int i = 0; i < H; ++i) e[i] += s.tmp[i];
        }
        // Node update from the sum of incoming (updated) edges.
        std::fill(s.agg.begin(), s.agg.end(), 0.0f);
        for (int k = 0; k < E; ++k) {
            float* d = s.agg.data() + static_cast<std::size_t>(crop.edge_dst[static_cast<std::size_t>(k)]) * uH;
            const float* e = s.e.data() + k * uH;
            for (int i = 0; i < H; ++i) d[i] += e[i];
        }
        for (int n = 0; n < V; ++n) {
            float* v = s.v.data() + n * uH;
            std::copy_n(v, H, s.ncat.data());
            std::copy_n(s.agg.data() + n * uH, H, s.ncat.data() + H);
            affine(blk.node1, s.ncat.data(), s.h.data());
            for (int i = 0; i < H; ++i) s.h[i] = std::max(s.h[i], 0.0f);
            affine(blk.node2, s.h.data(), s.tmp.data());
            for (int i = 0; i < H; ++i) v[i] += s.tmp[i];
        }
        if (!blk.has_global) continue;
        std::copy_n(s.g.data(), F, s.gcat.data());
        float* mv = s.gcat.data() + F;
        float* me = mv + H;
        std::fill(mv, mv + 2 * H, 0.0f);
        for (int n = 0; n < V; ++n)
            for (int i = 0; i < H; ++i) mv[i] += s.v[n * uH + i];
        for (int k = 0; k < E; ++k)
            for (int i = 0; i < H; ++i) me[i] += s.e[k * uH + i];
        for (int i = 0; i < H; ++i) {
            mv[i] /= static_cast<float>(V);
            me[i] /= static_cast<float>(E);
        }
        affine(blk.global1, s.gcat.data(), s.h.data());
        for (int i = 0; i < H; ++i) s.h[i] = std::max(s.h[i], 0.0f);
        affine(blk.global2, s.h.data(), s.tmp.data());
        for (int i = 0; i < F; ++i) s.g[i] += s.tmp[i];
    }

    // Heads.
    result.edge_logits.resize(static_cast<std::size_t>(E));
    result.near_logits.resize(a.proximity ? static_cast<std::size_t>(E) : 0);
    for (int k = 0; k < E; ++k) {
        const float* e = s.e.data() + k * uH;
        affine(m_edge_head, e, &result.edge_logits[static_cast<std::size_t>(k)]);
        if (!a.proximity) continue;
        affine(m_near1, e, s.h.data());
        for (int i = 0; i < H; ++i) s.h[i] = std::max(s.h[i], 0.0f);
        affine(m_near2, s.h.data(), s.tmp.data());
        for (int i = 0; i < H; ++i) s.tmp[i] = std::max(s.tmp[i], 0.0f);
        affine(m_near3, s.tmp.data(), &result.near_logits[static_cast<std::size_t>(k)]);
    }
}

}  // namespace sam::nav
