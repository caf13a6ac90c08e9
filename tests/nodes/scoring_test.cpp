#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "sam/error.hpp"
#include "sam/io/destinations.hpp"
#include "sam/io/graphml.hpp"
#include "sam/nn/model_file.hpp"
#include "sam/nodes/predict.hpp"
#include "sam_test_paths.hpp"

using namespace sam::nodes;

namespace {
NodeModel random_model(double scale, int patch = 61) {
    torch::manual_seed(11);
    NodeModel m;
    NodeNetOptions o;
    o.patch_size = patch;
    o.encoder.width_mult(0.35);
    m.net = NodeNet(o);
    m.net->eval();
    m.params = NodeModelParams::defaults_for("sketch");
    m.params.input_scale = scale;
    return m;
}

cv::Mat drawing() {
    cv::Mat img(90, 130, CV_8UC3, cv::Scalar::all(255));
    cv::line(img, {10, 45}, {120, 45}, cv::Scalar::all(0), 3);
    cv::line(img, {65, 5}, {65, 85}, cv::Scalar(0, 0, 200), 3);
    cv::circle(img, {30, 20}, 8, cv::Scalar(200, 0, 0), -1);
    return img;
}

// Largest score difference between two grids of the same shape.
double max_difference(const ScoreGrid& a, const ScoreGrid& b) {
    double worst = 0;
    for (std::size_t i = 0; i < a.scores.size(); ++i) worst = std::max(worst, std::abs(double(a.scores[i]) - b.scores[i]));
    return worst;
}

std::string temp_path(const std::string& name) {
    return (std::filesystem::temp_directory_path() / ("sam_nodes_test_" + name)).string();
}
}  // namespace

// The dense pass equals per-patch passes where grid points are lattice points (scale 1,
// step = network stride): the fully-convolutional evaluation is exact, not an approximation.
TEST(Scoring, DenseEqualsPerPatchOnTheLattice) {
    NodeModel m = random_model(1.0);
    const double step = m.net->stride();
    auto dense = score_grid(drawing(), m, step, ScoringMode::dense);
    auto patch = score_grid(drawing(), m, step, ScoringMode::per_patch, 64);
    ASSERT_EQ(dense.cols, patch.cols);
    ASSERT_EQ(dense.rows, patch.rows);
    EXPECT_LT(max_difference(dense, patch), 1e-4);
}

// On any grid (scale 0.5, 2.5 px: off the lattice) dense_exact samples the per-pixel lattice as
// per_patch crops it, so the two agree everywhere (and so must the clusters grown on them).
TEST(Scoring, DenseExactEqualsPerPatchOnTheGrid) {
    NodeModel m = random_model(0.5);
    auto exact = score_grid(drawing(), m, 2.5, ScoringMode::dense_exact);
    auto patch = score_grid(drawing(), m, 2.5, ScoringMode::per_patch, 64);
    ASSERT_EQ(exact.cols, patch.cols);
    ASSERT_EQ(exact.rows, patch.rows);
    EXPECT_LT(max_difference(exact, patch), 1e-4);
}

// Off the lattice (scale 0.5, 2.5 px grid) the dense map is interpolated: close, not equal.
TEST(Scoring, InterpolatedGridCoversTheMap) {
    NodeModel m = random_model(0.5);
    auto g = score_grid(drawing(), m, 2.5, ScoringMode::dense);
    EXPECT_EQ(g.cols, 52);  // floor(129 / 2.5) + 1
    EXPECT_EQ(g.rows, 36);
    for (float s : g.scores) {
        EXPECT_GE(s, 0.0f);
        EXPECT_LE(s, 1.0f);
    }
    EXPECT_THROW(score_grid(cv::Mat(), m, 2.5, ScoringMode::dense), std::invalid_argument);
}

// Test-time views average phi_node over a dihedral group, so the score grid of a mirrored or
// transposed map is the mirrored or transposed grid (the map's sides are grid multiples, so the
// transformed grid points are grid points). Catches views sampled at the wrong positions.
TEST(Scoring, ViewsMakeTheGridEquivariant) {
    NodeModel m = random_model(1.0, 41);
    cv::Mat img;
    cv::copyMakeBorder(drawing(), img, 0, 1, 0, 1, cv::BORDER_REPLICATE);  // 131 x 91: sides - 1 = k 2.5
    auto mirror = [](const ScoreGrid& g, int k) {  // the grid of view k (bit 0 x, bit 1 y, bit 2 transpose)
        ScoreGrid o = g;
        if (k & 4) std::swap(o.cols, o.rows);
        for (int r = 0; r < g.rows; ++r)
            for (int c = 0; c < g.cols; ++c) {
                int x = k & 1 ? g.cols - 1 - c : c, y = k & 2 ? g.rows - 1 - r : r;
                if (k & 4) std::swap(x, y);
                o.scores[static_cast<std::size_t>(y) * o.cols + x] = g.at(c, r);
            }
        return o;
    };
    auto transform = [](const cv::Mat& im, int k) {
        cv::Mat v = im.clone();
        if (k & 3) cv::flip(im, v, (k & 3) == 1 ? 1 : (k & 3) == 2 ? 0 : -1);
        if (k & 4) cv::transpose(v.clone(), v);
        return v;
    };
    const cv::Mat original = img.clone();
    for (int views : {2, 4, 8}) {
        const auto base = score_grid(img, m, 2.5, ScoringMode::dense, 256, 2, views);
        for (int k = 1; k < views; ++k) {
            const auto g = score_grid(transform(img, k), m, 2.5, ScoringMode::dense, 256, 2, views);
            const auto want = mirror(base, k);
            ASSERT_EQ(g.cols, want.cols) << views << " views, view " << k;
            EXPECT_LT(max_difference(g, want), 1e-4) << views << " views, view " << k;
        }
    }
    EXPECT_EQ(cv::norm(img, original, cv::NORM_INF), 0) << "scoring changed the caller's map";
    // One view is the plain dense read; the model's count is the default; others are refused.
    EXPECT_EQ(score_grid(img, m, 2.5, ScoringMode::dense, 256, 2, 1).scores, score_grid(img, m, 2.5, ScoringMode::dense).scores);
    EXPECT_THROW(score_grid(img, m, 2.5, ScoringMode::dense, 256, 2, 3), std::invalid_argument);
    m.params.views = 2;
    EXPECT_EQ(score_grid(img, m, 2.5, ScoringMode::dense).scores, score_grid(img, m, 2.5, ScoringMode::dense, 256, 2, 2).scores);
}

TEST(NodeModelFile, SaveLoadBitExactAndTypeChecked) {
    NodeModel m = random_model(0.5);
    m.params.threshold = 0.77;
    m.card["training"] = {{"seed", 5}};
    const std::string bytes = m.to_bytes();
    NodeModel back = NodeModel::from_bytes(bytes, "mem");
    EXPECT_EQ(back.params.threshold, 0.77);
    EXPECT_EQ(back.card["training"]["seed"], 5);
    EXPECT_EQ(back.card["patch_size"], 61);
    EXPECT_EQ(back.card["model_type"], "node");
    auto pa = m.net->named_parameters(true);
    for (const auto& p : back.net->named_parameters(true)) EXPECT_TRUE(torch::equal(p.value(), pa[p.key()]));
    auto ga = score_grid(drawing(), m, 2.5, ScoringMode::dense);
    auto gb = score_grid(drawing(), back, 2.5, ScoringMode::dense);
    EXPECT_EQ(ga.scores, gb.scores);
    // An edge model file is refused by the node loader.
    nlohmann::json card = {{"model_type", "edge"}, {"architecture", m.net->options().to_json()}};
    const std::string edge = sam::nn::serialize_model(card, *m.net);
    EXPECT_THROW(NodeModel::from_bytes(edge, "edge.model"), sam::FormatError);
    std::string v9 = bytes;
    v9[10] = '9';
    EXPECT_THROW(NodeModel::from_bytes(v9, "v9.model"), sam::FormatError);
}

TEST(Destinations, TextAndGraphml) {
    const std::string txt = temp_path("dest.txt");
    std::ofstream(txt) << "# x y\n10 20\n30.5,40\n\n";
    auto d = sam::io::read_destinations(txt);
    ASSERT_EQ(d.size(), 2u);
    EXPECT_EQ(d[1].x, 30.5);
    EXPECT_EQ(d[1].y, 40);
    std::ofstream(txt) << "10 20\n5 x\n";
    try {
        sam::io::read_destinations(txt);
        FAIL();
    } catch (const sam::FormatError& e) {
        EXPECT_NE(std::string(e.what()).find(":2:"), std::string::npos) << e.what();
    }
    sam::Sam s = make_node_sam({{1, 2, 0.9, 3}}, {{7, 8}}, 100, 50, "sketch");
    EXPECT_EQ(s.count(sam::NodeKind::changepoint), 1u);
    EXPECT_EQ(*s.node(0).score, 0.9);
    const std::string gml = temp_path("dest.graphml");
    sam::io::write_graphml(s, gml, true);
    auto g = sam::io::read_destinations(gml);
    ASSERT_EQ(g.size(), 1u);
    EXPECT_EQ(g[0].x, 7);
    std::filesystem::remove(txt);
    std::filesystem::remove(gml);
}
