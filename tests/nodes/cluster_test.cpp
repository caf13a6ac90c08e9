#include <cmath>

#include <gtest/gtest.h>

#include "sam/nodes/predict.hpp"

using namespace sam::nodes;

namespace {
ScoreGrid grid(int cols, int rows, double step) {
    ScoreGrid g;
    g.step = step;
    g.cols = cols;
    g.rows = rows;
    g.scores.assign(static_cast<std::size_t>(cols) * rows, 0.0f);
    return g;
}
void blob(ScoreGrid& g, double x, double y, double sigma, double peak) {
    for (int r = 0; r < g.rows; ++r)
        for (int c = 0; c < g.cols; ++c) {
            const double d2 = std::pow(c * g.step - x, 2) + std::pow(r * g.step - y, 2);
            float& s = g.scores[static_cast<std::size_t>(r) * g.cols + c];
            s = std::max(s, static_cast<float>(peak * std::exp(-d2 / (2 * sigma * sigma))));
        }
}
}  // namespace

TEST(GrowCompactClusters, OneNodePerSeparateBlobAtItsPeak) {
    ScoreGrid g = grid(80, 40, 2.5);
    blob(g, 50, 50, 5, 0.99);
    blob(g, 150, 30, 5, 0.97);
    auto pts = grow_compact_clusters(g, {0.5, 12, 0.6, 1});
    ASSERT_EQ(pts.size(), 2u);
    EXPECT_DOUBLE_EQ(pts[0].x, 50);
    EXPECT_DOUBLE_EQ(pts[0].y, 50);
    EXPECT_NEAR(pts[0].score, 0.99, 1e-6);
    EXPECT_DOUBLE_EQ(pts[1].x, 150);
    EXPECT_DOUBLE_EQ(pts[1].y, 30);
    EXPECT_GT(pts[0].cluster_size, 5);
}

TEST(GrowCompactClusters, ThresholdAndMinimumSize) {
    ScoreGrid g = grid(80, 40, 2.5);
    blob(g, 50, 50, 5, 0.99);
    blob(g, 150, 30, 5, 0.7);
    EXPECT_EQ(grow_compact_clusters(g, {0.8, 12, 0.6, 1}).size(), 1u);
    g.scores[static_cast<std::size_t>(5) * g.cols + 70] = 0.95f;  // isolated spike
    EXPECT_EQ(grow_compact_clusters(g, {0.8, 12, 0.6, 1}).size(), 2u);
    EXPECT_EQ(grow_compact_clusters(g, {0.8, 12, 0.6, 3}).size(), 1u);
    EXPECT_TRUE(grow_compact_clusters(g, {0.999, 12, 0.6, 1}).empty());
}

// A long ridge of high scores splits into compact pieces no wider than the radius allows.
TEST(GrowCompactClusters, LongRidgeSplitsIntoCompactClusters) {
    ScoreGrid g = grid(60, 10, 2.5);
    for (int c = 4; c < 56; ++c) g.scores[static_cast<std::size_t>(5) * g.cols + c] = 0.9f + 0.001f * c;
    auto pts = grow_compact_clusters(g, {0.5, 10, 0.0, 1});
    // 52 points 2.5 px apart = 127.5 px; clusters reach at most 10 px either side of a seed.
    EXPECT_GE(pts.size(), 6u);
    for (std::size_t i = 0; i < pts.size(); ++i)
        for (std::size_t j = i + 1; j < pts.size(); ++j) EXPECT_GT(std::abs(pts[i].x - pts[j].x), 10.0);
    EXPECT_DOUBLE_EQ(pts[0].x, 55 * 2.5);  // the best point seeds first
}

// An L-shaped region: with a convexity demand it is cut into convex parts.
TEST(GrowCompactClusters, ConvexityCutsAnLShape) {
    ScoreGrid g = grid(30, 30, 1.0);
    for (int r = 2; r < 26; ++r)
        for (int c = 2; c < 6; ++c) g.scores[static_cast<std::size_t>(r) * g.cols + c] = 0.95f;
    for (int r = 22; r < 26; ++r)
        for (int c = 2; c < 26; ++c) g.scores[static_cast<std::size_t>(r) * g.cols + c] = 0.95f;
    g.scores[static_cast<std::size_t>(24) * g.cols + 4] = 0.99f;  // seed at the corner
    EXPECT_EQ(grow_compact_clusters(g, {0.5, 100, 0.0, 1}).size(), 1u);
    EXPECT_GT(grow_compact_clusters(g, {0.5, 100, 0.8, 1}).size(), 1u);
}

TEST(GrowCompactClusters, Deterministic) {
    ScoreGrid g = grid(50, 50, 2.5);
    for (int i = 0; i < 10; ++i) blob(g, 10 + 11 * i, 100 - 9 * i, 4, 0.95);
    auto a = grow_compact_clusters(g, {0.5, 12, 0.6, 1});
    auto b = grow_compact_clusters(g, {0.5, 12, 0.6, 1});
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].x, b[i].x);
        EXPECT_EQ(a[i].y, b[i].y);
    }
}
