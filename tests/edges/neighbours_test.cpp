#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "sam/edges/neighbours.hpp"

using namespace sam::edges;

namespace {
std::vector<NodePoint> line_nodes() {
    // Centre at (100, 100); others east at growing distances, one north, one destination west.
    return {{100, 100, false}, {110, 100, false}, {130, 100, false}, {100, 80, false},
            {60, 100, true},   {190, 100, false}, {300, 100, false}};
}
CropOptions opts() {
    CropOptions o;
    o.window = 200;
    o.input_size = 50;  // 4 map px per input px
    o.k = 4;
    o.mark_radius = 1.0;
    return o;
}
}  // namespace

TEST(Neighbours, NearestFirstAndCroppedAway) {
    auto n = line_nodes();
    auto o = opts();
    o.k = 10;
    auto s = select_neighbours(n, 0, o);
    // Node 6 is 200 px away: outside the 200 px window (half 100), dropped.
    ASSERT_EQ(s.size(), 5u);
    EXPECT_EQ(s[0].index, 1);
    EXPECT_EQ(s[1].index, 3);  // 20 px north
    EXPECT_EQ(s[2].index, 2);  // 30 px east
    EXPECT_EQ(s[3].index, 4);
    EXPECT_EQ(s[4].index, 5);
    EXPECT_TRUE(s[3].destination);
    // Input coordinates: 4 map px per input px about the middle (25, 25).
    EXPECT_NEAR(s[0].u, 25 + 10 / 4.0, 1e-9);
    EXPECT_NEAR(s[0].v, 25, 1e-9);
    EXPECT_NEAR(s[1].v, 25 - 20 / 4.0, 1e-9);
    // K limits the count; min_distance leaves near nodes to smaller scales.
    o.k = 2;
    EXPECT_EQ(select_neighbours(n, 0, o).size(), 2u);
    o.k = 10;
    o.min_distance = 35;
    auto far = select_neighbours(n, 0, o);
    ASSERT_EQ(far.size(), 2u);
    EXPECT_EQ(far[0].index, 4);
}

TEST(Neighbours, AugmentationMovesNeighboursConsistently) {
    auto n = line_nodes();
    auto o = opts();
    CropTransform rot;
    rot.rotation_rad = M_PI / 2;  // counter-clockwise on screen: east goes to north (up)
    auto s = select_neighbours(n, 0, o, rot);
    ASSERT_GE(s.size(), 1u);
    EXPECT_EQ(s[0].index, 1);
    EXPECT_NEAR(s[0].u, 25, 1e-9);
    EXPECT_NEAR(s[0].v, 25 - 2.5, 1e-9);
    CropTransform mir;
    mir.mirror = true;  // east goes to west
    auto m = select_neighbours(n, 0, o, mir);
    EXPECT_NEAR(m[0].u, 25 - 2.5, 1e-9);
    EXPECT_NEAR(m[1].v, 25 - 5, 1e-9);  // north stays north
}

TEST(Neighbours, RasterisedChannelsAndMapFollowTheTransform) {
    // A map with a single red pixel block east of the centre.
    cv::Mat map(200, 200, CV_8UC3, cv::Scalar(255, 255, 255));
    map(cv::Rect(120, 96, 8, 8)).setTo(cv::Scalar(0, 0, 255));  // BGR red
    auto n = line_nodes();
    auto o = opts();
    auto prepared = prepare_map(map, o);
    auto nb = select_neighbours(n, 0, o);
    auto x = render_input(prepared, n[0], nb, o);
    ASSERT_EQ(x.sizes(), (std::vector<int64_t>{3 + 4, 50, 50}));
    // Neighbour channel k marks neighbour k: 1.0 for changepoints, 0.5 for the destination.
    EXPECT_FLOAT_EQ(x[3][25][27].item<float>(), 1.0f);    // node 1 at u = 27.5
    EXPECT_FLOAT_EQ(x[3 + 3][25][15].item<float>(), 0.5f);  // node 4 at u = 15
    EXPECT_FLOAT_EQ(x[3][25][15].item<float>(), 0.0f);
    // Red block at map x 120..128 -> input u 30..32 (bilinear: column 31 is inside it).
    EXPECT_GT(x[0][25][31].item<float>(), 0.9f);
    EXPECT_LT(x[1][25][31].item<float>(), 0.1f);
    // Mirrored: the block appears west, and so does neighbour 1.
    CropTransform mir;
    mir.mirror = true;
    auto nm = select_neighbours(n, 0, o, mir);
    auto xm = render_input(prepared, n[0], nm, o, mir);
    EXPECT_LT(xm[1][25][19].item<float>(), 0.1f);
    EXPECT_FLOAT_EQ(xm[3][25][22].item<float>(), 1.0f);
    // Per-neighbour encoding: one 4-channel input per neighbour slot.
    o.encoding = Encoding::per_neighbour;
    auto p = render_input(prepared, n[0], nb, o);
    ASSERT_EQ(p.sizes(), (std::vector<int64_t>{4, 4, 50, 50}));
    EXPECT_TRUE(torch::equal(p[1][3], x[4]));
    EXPECT_TRUE(torch::equal(p[2].slice(0, 0, 3), x.slice(0, 0, 3)));
    // Outside the map is zero.
    auto corner = render_input(prepared, {0, 0, false}, {}, opts());
    EXPECT_EQ(corner[0][0][0].item<float>(), 0.0f);
}
