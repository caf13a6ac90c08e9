// The torch-free GLN runtime: file checks (every fault is a FormatError naming the file),
// scores of the right shape, known values, edge-order equivariance and determinism. Models are
// built here from nav::gln_layout with random weights, so no LibTorch is needed.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <random>

#include <unistd.h>

#include <gtest/gtest.h>

#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/nav/gln.hpp"

using namespace sam;
using nav::Gln;

namespace {

nav::GlnArchitecture small_arch(bool proximity = true) {
    nav::GlnArchitecture a;
    a.frames = 4;
    a.columns = 48;
    a.feature = 16;
    a.hidden = 24;  // not a multiple of 16: exercises the kernel's tail paths
    a.proximity = proximity;
    return a;
}

std::string random_model(const nav::GlnArchitecture& a, unsigned seed, float scale = 0.3f) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> n(0.0f, scale);
    auto tensors = nav::gln_layout(a);
    for (auto& t : tensors) {
        t.data.resize(t.numel());
        for (auto& v : t.data) v = n(rng);
    }
    return nav::gln_serialize({{"note", "test"}}, a, tensors);
}

nav::Crop random_crop(int edges, int behaviours, unsigned seed) {
    std::mt19937 rng(seed);
    nav::Crop c;
    const int nodes = std::max(2, edges * 2 / 3);
    for (int i = 0; i < nodes; ++i) {
        c.nodes.push_back(static_cast<NodeId>(i));
        c.node_kind.push_back(static_cast<int>(rng() % 5 == 0));
    }
    for (int k = 0; k < edges; ++k) {
        c.edges.push_back(EdgeId{});  // the GLN reads only the count
        const int s = static_cast<int>(rng() % static_cast<unsigned>(nodes));
        int d = static_cast<int>(rng() % static_cast<unsigned>(nodes - 1));
        if (d >= s) ++d;
        c.edge_src.push_back(s);
        c.edge_dst.push_back(d);
        c.edge_behaviour.push_back(static_cast<int>(rng() % static_cast<unsigned>(behaviours)));
        c.edge_slot.push_back(static_cast<int>(rng() % 4));
    }
    c.centre = 0;
    return c;
}

std::vector<float> random_frames(const nav::GlnArchitecture& a, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 4.5f);
    std::vector<float> f(static_cast<std::size_t>(a.frames * a.columns));
    for (auto& v : f) v = rng() % 10 == 0 ? 0.0f : u(rng);
    return f;
}

// Runs f and returns the FormatError's message ("" when none was thrown).
template <class F>
std::string format_error(F f) {
    try {
        f();
    } catch (const FormatError& e) {
        return e.what();
    }
    return {};
}

}  // namespace

TEST(Gln, ParseRejectsBadFilesWithTheFileName) {
    const auto a = small_arch();
    const std::string good = random_model(a, 1);
    EXPECT_NO_THROW(Gln::parse(good, "m.gln"));

    auto msg = format_error([] { Gln::parse("", "empty.gln"); });
    EXPECT_NE(msg.find("empty.gln"), std::string::npos) << msg;
    EXPECT_NE(msg.find("not a sam model"), std::string::npos) << msg;

    msg = format_error([&] { Gln::parse(good.substr(0, good.size() / 2), "cut.gln"); });
    EXPECT_NE(msg.find("cut.gln"), std::string::npos) << msg;
    EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
    msg = format_error([&] { Gln::parse(good.substr(0, 40), "cut.gln"); });
    EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;

    std::string flipped = good;
    flipped[flipped.size() - 7] ^= 0x10;
    msg = format_error([&] { Gln::parse(flipped, "flip.gln"); });
    EXPECT_NE(msg.find("flip.gln"), std::string::npos) << msg;
    EXPECT_NE(msg.find("checksum"), std::string::npos) << msg;

    std::string extra = good + "x";
    msg = format_error([&] { Gln::parse(extra, "long.gln"); });
    EXPECT_NE(msg.find("long.gln"), std::string::npos) << msg;

    // Same-length edits of the card keep the header valid.
    std::string other = good;
    const auto at = other.find("\"model_type\": \"gln\"");
    ASSERT_NE(at, std::string::npos);
    other.replace(at, 19, "\"model_type\": \"edg\"");
    msg = format_error([&] { Gln::parse(other, "type.gln"); });
    EXPECT_NE(msg.find("type.gln"), std::string::npos) << msg;
    EXPECT_NE(msg.find("model type is 'edg'"), std::string::npos) << msg;

    std::string shape = good;
    const auto h = shape.find("\"hidden\": 24");
    ASSERT_NE(h, std::string::npos);
    shape.replace(h, 12, "\"hidden\": 32");
    msg = format_error([&] { Gln::parse(shape, "shape.gln"); });
    EXPECT_NE(msg.find("shape.gln"), std::string::npos) << msg;
    EXPECT_NE(msg.find("shape mismatch"), std::string::npos) << msg;

    std::string fmt = good;
    const auto w = fmt.find("raw-f32-le");
    ASSERT_NE(w, std::string::npos);
    fmt.replace(w, 10, "raw-f16-le");
    msg = format_error([&] { Gln::parse(fmt, "fmt.gln"); });
    EXPECT_NE(msg.find("weights format"), std::string::npos) << msg;

    msg = format_error([&] { Gln::parse("SAM-MODEL 1\n2\n{}\nxx", "card.gln"); });
    EXPECT_NE(msg.find("card.gln"), std::string::npos) << msg;
}

TEST(Gln, LoadsFromFileAndReportsMissingFiles) {
    const auto dir = std::filesystem::temp_directory_path() / ("sam_gln_nav_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto path = (dir / "m.gln").string();
    io::write_all(path, random_model(small_arch(), 2));
    const auto g = Gln::load(path);
    EXPECT_EQ(g.frames(), 4);
    EXPECT_EQ(g.columns(), 48);
    EXPECT_FLOAT_EQ(g.max_range(), 3.5f);
    EXPECT_TRUE(g.has_proximity());
    EXPECT_EQ(g.card().at("model_type"), "gln");
    EXPECT_EQ(g.card().at("note"), "test");
    EXPECT_THROW(Gln::load((dir / "none.gln").string()), IoError);
    std::filesystem::remove_all(dir);
}

TEST(Gln, OneLogitPerCropEdge) {
    const auto a = small_arch();
    const auto g = Gln::parse(random_model(a, 3), "m.gln");
    const auto frames = random_frames(a, 4);
    for (int edges : {1, 2, 7, 60}) {
        auto crop = random_crop(edges, a.behaviours, static_cast<unsigned>(edges));
        if (edges == 1) {  // one edge between two nodes
            crop = nav::Crop{};
            crop.nodes = {0, 1};
            crop.node_kind = {0, 1};
            crop.edges = {EdgeId{}};
            crop.edge_src = {0};
            crop.edge_dst = {1};
            crop.edge_behaviour = {2};
            crop.edge_slot = {0};
            crop.centre = 0;
        }
        const auto s = g.score(frames, crop);
        ASSERT_EQ(s.edge_logits.size(), static_cast<std::size_t>(edges));
        ASSERT_EQ(s.near_logits.size(), static_cast<std::size_t>(edges));
        for (float v : s.edge_logits) EXPECT_TRUE(std::isfinite(v));
        for (float v : s.near_logits) EXPECT_TRUE(std::isfinite(v));
    }
    const auto heu = Gln::parse(random_model(small_arch(false), 5), "heu.gln");
    EXPECT_FALSE(heu.has_proximity());
    const auto s = heu.score(frames, random_crop(9, a.behaviours, 6));
    EXPECT_EQ(s.edge_logits.size(), 9u);
    EXPECT_TRUE(s.near_logits.empty());
}

TEST(Gln, KnownValuesFromBiasOnlyWeights) {
    auto a = small_arch();
    auto tensors = nav::gln_layout(a);
    for (auto& t : tensors) {
        t.data.assign(t.numel(), 0.0f);
        if (t.name == "edge_head.bias") t.data[0] = 0.5f;
        if (t.name == "near_fc3.bias") t.data[0] = -1.25f;
    }
    const auto g = Gln::parse(nav::gln_serialize({}, a, tensors), "zero.gln");
    const auto s = g.score(random_frames(a, 7), random_crop(11, a.behaviours, 8));
    for (float v : s.edge_logits) EXPECT_EQ(v, 0.5f);
    for (float v : s.near_logits) EXPECT_EQ(v, -1.25f);
}

TEST(Gln, EdgeOrderDoesNotChangeAnEdgesScore) {
    const auto a = small_arch();
    const auto g = Gln::parse(random_model(a, 9), "m.gln");
    const auto frames = random_frames(a, 10);
    const auto crop = random_crop(20, a.behaviours, 11);
    std::vector<int> perm(20);
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), std::mt19937(12));
    nav::Crop p = crop;
    for (int k = 0; k < 20; ++k) {
        const auto u = static_cast<std::size_t>(k), from = static_cast<std::size_t>(perm[u]);
        p.edges[u] = crop.edges[from];
        p.edge_src[u] = crop.edge_src[from];
        p.edge_dst[u] = crop.edge_dst[from];
        p.edge_behaviour[u] = crop.edge_behaviour[from];
        p.edge_slot[u] = crop.edge_slot[from];
    }
    const auto s0 = g.score(frames, crop), s1 = g.score(frames, p);
    for (std::size_t k = 0; k < 20; ++k) {
        EXPECT_NEAR(s1.edge_logits[k], s0.edge_logits[static_cast<std::size_t>(perm[k])], 1e-4);
        EXPECT_NEAR(s1.near_logits[k], s0.near_logits[static_cast<std::size_t>(perm[k])], 1e-4);
    }
}

TEST(Gln, DeterministicAndReusesScratchAcrossSizes) {
    const auto a = small_arch();
    const auto bytes = random_model(a, 13);
    const auto g1 = Gln::parse(bytes, "m.gln"), g2 = Gln::parse(bytes, "m.gln");
    const auto frames = random_frames(a, 14);
    const auto big = random_crop(50, a.behaviours, 15), small = random_crop(5, a.behaviours, 16);
    const auto first = g1.score(frames, small);
    g1.score(frames, big);  // a bigger crop in between must not change a smaller one's scores
    const auto again = g1.score(frames, small);
    const auto other = g2.score(frames, small);
    EXPECT_EQ(first.edge_logits, again.edge_logits);
    EXPECT_EQ(first.near_logits, again.near_logits);
    EXPECT_EQ(first.edge_logits, other.edge_logits);
    // Scores depend on the frames.
    EXPECT_NE(g1.score(random_frames(a, 17), small).edge_logits, first.edge_logits);
}

TEST(Gln, WrongInputsAreInvalidArguments) {
    const auto a = small_arch();
    const auto g = Gln::parse(random_model(a, 18), "m.gln");
    const auto frames = random_frames(a, 19);
    const auto crop = random_crop(6, a.behaviours, 20);
    EXPECT_THROW(g.score(std::vector<float>(frames.size() - 1), crop), std::invalid_argument);
    EXPECT_THROW(g.score(frames, nav::Crop{}), std::invalid_argument);
    auto bad = crop;
    bad.edge_behaviour[2] = a.behaviours;
    EXPECT_THROW(g.score(frames, bad), std::invalid_argument);
    bad = crop;
    bad.edge_dst[1] = static_cast<int>(crop.nodes.size());
    EXPECT_THROW(g.score(frames, bad), std::invalid_argument);
    bad = crop;
    bad.node_kind.pop_back();
    EXPECT_THROW(g.score(frames, bad), std::invalid_argument);
    bad = crop;
    bad.node_kind[0] = 2;
    EXPECT_THROW(g.score(frames, bad), std::invalid_argument);
}

TEST(Gln, InputNormalisationAndFrameStacking) {
    const float in[] = {1.75f, 0.0f, -1.0f, 7.0f, NAN, INFINITY};
    float out[6];
    nav::gln_normalise(in, out, 6, 3.5f);
    EXPECT_FLOAT_EQ(out[0], 0.5f);
    EXPECT_EQ(out[1], 0.0f);
    EXPECT_EQ(out[2], 0.0f);
    EXPECT_FLOAT_EQ(out[3], 1.0f);
    EXPECT_EQ(out[4], 0.0f);
    EXPECT_EQ(out[5], 0.0f);

    std::vector<nav::Frame> recent(2);
    recent[0].depth = {1, 2};
    recent[1].depth = {3, 4};
    EXPECT_EQ(nav::stack_frames(recent, 4, 2), (std::vector<float>{1, 2, 1, 2, 1, 2, 3, 4}));
    EXPECT_EQ(nav::stack_frames(recent, 1, 2), (std::vector<float>{3, 4}));
    EXPECT_THROW(nav::stack_frames({}, 4, 2), std::invalid_argument);
    EXPECT_THROW(nav::stack_frames(recent, 4, 3), std::invalid_argument);
}

TEST(Gln, SerializeChecksTheLayout) {
    auto a = small_arch();
    auto tensors = nav::gln_layout(a);
    for (auto& t : tensors) t.data.assign(t.numel(), 0.0f);
    auto wrong = tensors;
    wrong.pop_back();
    EXPECT_THROW(nav::gln_serialize({}, a, wrong), std::invalid_argument);
    wrong = tensors;
    wrong[0].data.pop_back();
    EXPECT_THROW(nav::gln_serialize({}, a, wrong), std::invalid_argument);
    a.columns = 0;
    EXPECT_THROW(nav::gln_layout(a), std::invalid_argument);
}
