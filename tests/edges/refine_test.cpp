// Map-aware post-processing (lib/src/edges/refine.cpp): free-space paths, turn sides and
// isolated changepoints. Maps are small synthetic images: white (255) paper, black (0) ink.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "sam/edges/refine.hpp"
#include "sam/graph/sam.hpp"

using namespace sam;
using namespace sam::edges;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

cv::Mat paper(int w = 200, int h = 200) { return cv::Mat(h, w, CV_8UC1, cv::Scalar(255)); }

// A vertical 1-px wall at x = 100 from y = 100 to the bottom edge: the only way from the left
// half to the right half is over its top end.
cv::Mat wall_with_gap_at_top() {
    cv::Mat m = paper();
    cv::line(m, {100, 100}, {100, 199}, cv::Scalar(0), 1);
    return m;
}

FreeSpaceOptions raw_grid() {  // no dilation, one cell per pixel
    FreeSpaceOptions o;
    o.dilate_px = 0;
    o.cell_px = 1;
    return o;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// FreeSpace

TEST(FreeSpace, StraightCorridorHasNoDetour) {
    cv::Mat m = paper();
    cv::line(m, {10, 80}, {190, 80}, cv::Scalar(0), 1);
    cv::line(m, {10, 120}, {190, 120}, cv::Scalar(0), 1);
    FreeSpace fs(m);
    ASSERT_FALSE(fs.empty());
    const cv::Point2d a{20, 100}, b{180, 100};
    const double d = fs.detour(a, b, 3.0);
    EXPECT_GE(d, 1.0);
    EXPECT_LE(d, 1.1);
    EXPECT_NEAR(fs.path_length(a, b, 1000), 160.0, 2 * fs.cell_px());
}

TEST(FreeSpace, WallWithoutGapBlocksEverything) {
    cv::Mat m = paper();
    cv::line(m, {100, 0}, {100, 199}, cv::Scalar(0), 1);  // top edge to bottom edge
    FreeSpace fs(m);
    const cv::Point2d a{50, 100}, b{150, 100};
    EXPECT_EQ(fs.detour(a, b, 3.0), kInf);
    EXPECT_EQ(fs.path_length(a, b, 1e6), kInf);  // not even the long way round: the map's edge is closed
    // Same side of the wall: free.
    EXPECT_NEAR(fs.detour({20, 100}, {80, 100}, 3.0), 1.0, 1e-9);
}

TEST(FreeSpace, WallWithGapAtOneEndGivesTheGeometricDetour) {
    FreeSpace fs(wall_with_gap_at_top());
    const cv::Point2d a{50, 150}, b{150, 150};
    // Over the wall's top end (100, 100): two legs of hypot(50, 50).
    const double geometric = 2 * std::hypot(50.0, 50.0);  // 141.4, straight 100
    const double len = fs.path_length(a, b, 1000);
    ASSERT_TRUE(std::isfinite(len));
    // Never shorter than the true detour; longer by at most the wall's inflation (dilation and
    // cells: the path must clear the wall's blocked cells) and the 8-grid's octile excess.
    EXPECT_GE(len, geometric - 1.0);
    EXPECT_LE(len, geometric + 16.0);
    const double d = fs.detour(a, b, 3.0);
    ASSERT_TRUE(std::isfinite(d));
    EXPECT_GT(d, 1.3);
    EXPECT_NEAR(d, len / 100.0, 1e-9);
    // A ratio below the detour: +inf.
    EXPECT_EQ(fs.detour(a, b, 1.3), kInf);
    // The detour is symmetric.
    EXPECT_NEAR(fs.path_length(b, a, 1000), len, 1e-9);
}

TEST(FreeSpace, BlockedOnInkFreeOnPaperBlockedOutside) {
    cv::Mat m = paper();
    cv::line(m, {100, 20}, {100, 180}, cv::Scalar(0), 1);
    FreeSpace fs(m);
    EXPECT_TRUE(fs.blocked({100, 100}));
    EXPECT_TRUE(fs.blocked({100.5, 50.2}));
    EXPECT_TRUE(fs.blocked({101, 100}));
    EXPECT_TRUE(fs.blocked({99, 100}));   // ink grown by one pixel reaches cell 49 (x 98-99)
    EXPECT_FALSE(fs.blocked({97, 100}));  // cell 48 (x 96-97) stays free
    EXPECT_FALSE(fs.blocked({102, 100}));
    // One cell per pixel: dilate_px decides whether the pixels beside the line are blocked.
    FreeSpaceOptions o = raw_grid();
    FreeSpace thin(m, o);
    EXPECT_TRUE(thin.blocked({100, 100}));
    EXPECT_FALSE(thin.blocked({99, 100}));
    EXPECT_FALSE(thin.blocked({101, 100}));
    o.dilate_px = 2;
    FreeSpace grown(m, o);
    EXPECT_TRUE(grown.blocked({98, 100}));
    EXPECT_TRUE(grown.blocked({102, 100}));
    EXPECT_FALSE(grown.blocked({97, 100}));
    EXPECT_FALSE(grown.blocked({103, 100}));
    EXPECT_FALSE(fs.blocked({50, 100}));
    EXPECT_FALSE(fs.blocked({150, 100}));
    EXPECT_FALSE(fs.blocked({100, 5}));    // beyond the line's end
    EXPECT_FALSE(fs.blocked({0, 0}));
    EXPECT_FALSE(fs.blocked({199.5, 199.5}));
    EXPECT_TRUE(fs.blocked({-1, 100}));
    EXPECT_TRUE(fs.blocked({-0.01, 100}));
    EXPECT_TRUE(fs.blocked({100, -3}));
    EXPECT_TRUE(fs.blocked({200, 100}));
    EXPECT_TRUE(fs.blocked({100, 250}));
    EXPECT_TRUE(fs.blocked({std::numeric_limits<double>::quiet_NaN(), 10}));
    EXPECT_GT(fs.blocked_fraction(), 0.0);
    EXPECT_LT(fs.blocked_fraction(), 0.05);
}

TEST(FreeSpace, InkThresholdDecidesWhatIsInk) {
    cv::Mat m = paper();
    cv::line(m, {100, 0}, {100, 199}, cv::Scalar(150), 1);  // light grey: not ink at the default 100
    FreeSpace light(m);
    EXPECT_FALSE(light.blocked({100, 100}));
    EXPECT_EQ(light.blocked_fraction(), 0.0);
    EXPECT_TRUE(std::isfinite(light.path_length({50, 100}, {150, 100}, 1000)));
    FreeSpaceOptions o;
    o.ink_threshold = 200;
    FreeSpace dark(m, o);
    EXPECT_TRUE(dark.blocked({100, 100}));
    EXPECT_EQ(dark.path_length({50, 100}, {150, 100}, 1000), kInf);
}

TEST(FreeSpace, EndDeepInInkIsUnknown) {
    cv::Mat m = paper();
    cv::rectangle(m, cv::Point{70, 70}, cv::Point{130, 130}, cv::Scalar(0), cv::FILLED);
    FreeSpace fs(m);
    const cv::Point2d centre{100, 100}, outside{20, 20};
    ASSERT_TRUE(fs.blocked(centre));
    // 30 px from free space, snap_px is 12.
    EXPECT_TRUE(std::isnan(fs.path_length(centre, outside, 1000)));
    EXPECT_TRUE(std::isnan(fs.path_length(outside, centre, 1000)));
    EXPECT_TRUE(std::isnan(fs.detour(centre, outside, 3.0)));
    EXPECT_TRUE(std::isnan(fs.detour(outside, centre, 3.0)));
    // An end just inside the blob's edge snaps to the free space next to it.
    const cv::Point2d near_edge{73, 100};
    ASSERT_TRUE(fs.blocked(near_edge));
    const double len = fs.path_length(near_edge, {20, 100}, 1000);
    ASSERT_TRUE(std::isfinite(len));
    EXPECT_NEAR(len, 47.0, 4.0);  // from the free space at the blob's grown edge (x ~ 67) to x = 20
    // With a snap radius large enough the centre snaps too.
    FreeSpaceOptions o;
    o.snap_px = 40;
    FreeSpace wide(m, o);
    EXPECT_TRUE(std::isfinite(wide.path_length(centre, outside, 1000)));
}

TEST(FreeSpace, PathLongerThanMaxLengthIsInfinite) {
    FreeSpace fs(wall_with_gap_at_top());
    const cv::Point2d a{50, 150}, b{150, 150};
    const double len = fs.path_length(a, b, 1e6);
    ASSERT_TRUE(std::isfinite(len));
    ASSERT_GT(len, 130.0);
    EXPECT_EQ(fs.path_length(a, b, 130.0), kInf);  // the straight line (100) would fit, but is walled off
    EXPECT_EQ(fs.path_length(a, b, len - 2.5), kInf);
    EXPECT_NEAR(fs.path_length(a, b, len + 0.5), len, 1e-9);
    EXPECT_NEAR(fs.path_length(a, b, len), len, 1e-9);  // at most max_length: the bound itself is in
    // Unreachable budget for a free straight line too.
    EXPECT_EQ(fs.path_length({20, 50}, {180, 50}, 100.0), kInf);
    EXPECT_NEAR(fs.path_length({20, 50}, {180, 50}, 170.0), 160.0, 1e-9);
}

TEST(FreeSpace, ThinDiagonalLineCannotBeCrossed) {
    cv::Mat m = paper();
    cv::line(m, {0, 0}, {199, 199}, cv::Scalar(0), 1, cv::LINE_8);  // corner to corner
    cv::Mat shallow = paper();
    cv::line(shallow, {0, 0}, {199, 120}, cv::Scalar(0), 1, cv::LINE_8);  // left edge to right edge
    FreeSpaceOptions no_dilation;
    no_dilation.dilate_px = 0;
    for (const auto& o : {FreeSpaceOptions{}, raw_grid(), no_dilation}) {
        SCOPED_TRACE("dilate_px " + std::to_string(o.dilate_px) + ", cell_px " + std::to_string(o.cell_px));
        FreeSpace fs(m, o);
        EXPECT_EQ(fs.path_length({150, 50}, {50, 150}, 1e6), kInf);
        EXPECT_EQ(fs.detour({150, 50}, {50, 150}, 10.0), kInf);
        EXPECT_TRUE(std::isfinite(fs.path_length({150, 50}, {190, 100}, 1e6)));  // same side
        FreeSpace fs2(shallow, o);
        EXPECT_EQ(fs2.path_length({150, 30}, {50, 150}, 1e6), kInf);
        EXPECT_TRUE(std::isfinite(fs2.path_length({150, 30}, {20, 5}, 1e6)));
    }
    // Positive control: the same diagonal with a gap at its lower end can be passed.
    cv::Mat gap = paper();
    cv::line(gap, {0, 0}, {170, 170}, cv::Scalar(0), 1, cv::LINE_8);
    FreeSpace fs(gap);
    EXPECT_TRUE(std::isfinite(fs.path_length({150, 50}, {50, 150}, 1e6)));
}

TEST(FreeSpace, Deterministic) {
    cv::Mat m = wall_with_gap_at_top();
    cv::rectangle(m, cv::Point{30, 30}, cv::Point{60, 80}, cv::Scalar(0), 2);
    cv::line(m, {140, 20}, {180, 140}, cv::Scalar(0), 1);
    FreeSpace fs(m), again(m);
    const cv::Point2d a{20, 190}, b{190, 60};
    const double first = fs.path_length(a, b, 1e6);
    ASSERT_TRUE(std::isfinite(first));
    EXPECT_EQ(fs.path_length(a, b, 1e6), first);
    EXPECT_EQ(again.path_length(a, b, 1e6), first);
    EXPECT_EQ(fs.detour(a, b, 5.0), again.detour(a, b, 5.0));
    EXPECT_EQ(fs.blocked_fraction(), again.blocked_fraction());
}

TEST(FreeSpace, RejectsOtherDepthsAndBadOptions) {
    EXPECT_THROW(FreeSpace(cv::Mat(50, 50, CV_16UC1, cv::Scalar(65535))), std::invalid_argument);
    EXPECT_THROW(FreeSpace(cv::Mat(50, 50, CV_32FC1, cv::Scalar(1.0))), std::invalid_argument);
    EXPECT_THROW(FreeSpace(cv::Mat(50, 50, CV_8UC2, cv::Scalar(255, 255))), std::invalid_argument);
    FreeSpaceOptions o;
    o.cell_px = 0;
    EXPECT_THROW(FreeSpace(paper(), o), std::invalid_argument);
    o = {};
    o.dilate_px = -1;
    EXPECT_THROW(FreeSpace(paper(), o), std::invalid_argument);
    o = {};
    o.snap_px = -1;
    EXPECT_THROW(FreeSpace(paper(), o), std::invalid_argument);
    o = {};
    o.snap_px = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(FreeSpace(paper(), o), std::invalid_argument);
    EXPECT_NO_THROW(FreeSpace(paper(), raw_grid()));
}

TEST(FreeSpace, EmptyMapKnowsNothing) {
    FreeSpace none, empty_image{cv::Mat()};
    for (const FreeSpace* fs : {&none, &empty_image}) {
        EXPECT_TRUE(fs->empty());
        EXPECT_TRUE(fs->blocked({1, 1}));
        EXPECT_TRUE(std::isnan(fs->path_length({1, 1}, {50, 50}, 1000)));
        EXPECT_TRUE(std::isnan(fs->detour({1, 1}, {50, 50}, 3.0)));
    }
}

TEST(FreeSpace, OneThreeAndFourChannelsAgree) {
    cv::Mat grey = wall_with_gap_at_top();
    cv::Mat bgr(grey.size(), CV_8UC3, cv::Scalar(255, 255, 255));
    cv::line(bgr, {100, 100}, {100, 199}, cv::Scalar(0, 0, 0), 1);
    cv::Mat bgra(grey.size(), CV_8UC4, cv::Scalar(255, 255, 255, 255));
    cv::line(bgra, {100, 100}, {100, 199}, cv::Scalar(0, 0, 0, 255), 1);
    const cv::Point2d a{50, 150}, b{150, 150};
    FreeSpace g(grey), c3(bgr), c4(bgra);
    const double len = g.path_length(a, b, 1000);
    ASSERT_TRUE(std::isfinite(len));
    ASSERT_GT(len, 130.0);
    for (const FreeSpace* fs : {&c3, &c4}) {
        EXPECT_TRUE(fs->blocked({100, 150}));
        EXPECT_FALSE(fs->blocked({50, 150}));
        EXPECT_EQ(fs->path_length(a, b, 1000), len);
        EXPECT_EQ(fs->blocked_fraction(), g.blocked_fraction());
    }
}

TEST(FreeSpace, EndsCloserThanTwoCellsHaveNoDetour) {
    cv::Mat m = paper();
    cv::line(m, {100, 0}, {100, 199}, cv::Scalar(0), 1);
    FreeSpace fs(m);
    EXPECT_EQ(fs.detour({98, 100}, {101, 100}, 3.0), 1.0);  // 3 px < 2 cells of 2 px
}

// ---------------------------------------------------------------------------------------------
// correct_turn_sides. Image coordinates, y down: a heading up the screen is (0, -1) and its left
// is -x on the screen.

namespace {

struct Turns : ::testing::Test {
    Sam sam{BehaviourSet::decision()};
    int left = -1, fwd = -1, right = -1;
    NodeId u{}, north{}, south{}, west{}, east{};

    void SetUp() override {
        left = sam.behaviours().index_of("turn-left");
        fwd = sam.behaviours().index_of("go-forward");
        right = sam.behaviours().index_of("turn-right");
        ASSERT_EQ(left, 0);
        ASSERT_EQ(fwd, 1);
        ASSERT_EQ(right, 2);
        u = sam.add_node(NodeKind::changepoint, 100, 100, "u");
        north = sam.add_node(NodeKind::changepoint, 100, 0, "north");
        south = sam.add_node(NodeKind::changepoint, 100, 200, "south");
        west = sam.add_node(NodeKind::changepoint, 0, 100, "west");
        east = sam.add_node(NodeKind::changepoint, 200, 100, "east");
    }
};

}  // namespace

TEST_F(Turns, WestLabelledRightBecomesLeft) {
    const auto f = sam.add_edge(u, north, fwd, 0);
    const auto t = sam.add_edge(u, west, right, 0);
    EXPECT_EQ(correct_turn_sides(sam, 0.35), 1u);
    EXPECT_EQ(sam.edge(t).behaviour, left);
    EXPECT_EQ(sam.edge(t).slot, 0);
    EXPECT_EQ(sam.edge(f).behaviour, fwd);
    EXPECT_EQ(sam.num_edges(), 2u);
    EXPECT_EQ(correct_turn_sides(sam, 0.35), 0u);  // idempotent
}

TEST_F(Turns, EastLabelledLeftBecomesRight) {
    sam.add_edge(u, north, fwd, 0);
    const auto t = sam.add_edge(u, east, left, 0);
    EXPECT_EQ(correct_turn_sides(sam, 0.35), 1u);
    EXPECT_EQ(sam.edge(t).behaviour, right);
}

TEST_F(Turns, CorrectLabelsAreKept) {
    sam.add_edge(u, north, fwd, 0);
    const auto l = sam.add_edge(u, west, left, 0);
    const auto r = sam.add_edge(u, east, right, 0);
    EXPECT_EQ(correct_turn_sides(sam, 0.35), 0u);
    EXPECT_EQ(sam.edge(l).behaviour, left);
    EXPECT_EQ(sam.edge(r).behaviour, right);
}

TEST_F(Turns, NearlyStraightAheadIsLeftAlone) {
    sam.add_edge(u, north, fwd, 0);
    const auto ahead_right = sam.add_node(NodeKind::changepoint, 110, 0);  // sin ~ 0.1 to the right
    const auto t = sam.add_edge(u, ahead_right, left, 0);
    EXPECT_EQ(correct_turn_sides(sam, 0.35), 0u);
    EXPECT_EQ(sam.edge(t).behaviour, left);
}

TEST_F(Turns, ThresholdIsOnTheSine) {
    sam.add_edge(u, north, fwd, 0);
    // 30 degrees right of straight ahead: |sin| = 0.5.
    const auto v = sam.add_node(NodeKind::changepoint, 100 + 50, 100 - 50 * std::sqrt(3.0));
    const auto t = sam.add_edge(u, v, left, 0);
    EXPECT_EQ(correct_turn_sides(sam, 0.6), 0u);
    EXPECT_EQ(sam.edge(t).behaviour, left);
    EXPECT_EQ(correct_turn_sides(sam, 0.35), 1u);
    EXPECT_EQ(sam.edge(t).behaviour, right);
}

TEST_F(Turns, NoHeadingNoChange) {
    const auto t = sam.add_edge(u, west, right, 0);
    const auto t1 = sam.add_edge(u, east, left, 1);
    sam.add_edge(west, u, left, 0);  // a turn into u is no go-forward of u either
    EXPECT_EQ(correct_turn_sides(sam, 0.35), 0u);
    EXPECT_EQ(sam.edge(t).behaviour, right);
    EXPECT_EQ(sam.edge(t1).behaviour, left);
}

TEST_F(Turns, ForwardEdgesIntoTheNodeGiveNoHeading) {
    sam.add_edge(north, u, fwd, 0);  // in-edge: heading is from u's out-edges only
    const auto t = sam.add_edge(u, west, right, 0);
    EXPECT_EQ(correct_turn_sides(sam, 0.35), 0u);
    EXPECT_EQ(sam.edge(t).behaviour, right);
}

TEST_F(Turns, HeadingFromTheOppositeSlot) {
    sam.add_edge(u, south, fwd, 1);  // slot 1 heads south, so slot 0 heads north
    const auto t0 = sam.add_edge(u, west, right, 0);
    EXPECT_EQ(correct_turn_sides(sam, 0.35), 1u);
    EXPECT_EQ(sam.edge(t0).behaviour, left);
}

TEST_F(Turns, HeadingFromTheOppositeSlotAcrossTheScreen) {
    sam.add_edge(u, east, fwd, 1);  // slot 1 heads east, so slot 0 heads west
    // Heading west on the screen (y down), the left is +y: south. North is on the right.
    const auto t0 = sam.add_edge(u, north, left, 0);
    const auto t0s = sam.add_edge(u, south, right, 0);
    // Both are wrong, but each wants the behaviour the other holds in slot 0, and the rule is to
    // relabel only where the other turn is free: neither changes (a limitation, see refine.hpp).
    EXPECT_EQ(correct_turn_sides(sam, 0.35), 0u);
    EXPECT_EQ(sam.edge(t0).behaviour, left);
    EXPECT_EQ(sam.edge(t0s).behaviour, right);
    boost::remove_edge(t0s, sam.graph());
    EXPECT_EQ(correct_turn_sides(sam, 0.35), 1u);
    EXPECT_EQ(sam.edge(*sam.find_edge(u, north)).behaviour, right);
}

TEST_F(Turns, EachSlotHasItsOwnHeading) {
    sam.add_edge(u, north, fwd, 0);
    const auto t0 = sam.add_edge(u, west, left, 0);  // heading north, west is left: correct
    const auto t1 = sam.add_edge(u, west, left, 1);  // heading south, west is right: wrong
    EXPECT_EQ(correct_turn_sides(sam, 0.35), 1u);
    EXPECT_EQ(sam.edge(t0).behaviour, left);
    EXPECT_EQ(sam.edge(t1).behaviour, right);
}

TEST_F(Turns, WantedBehaviourTakenInTheSlot) {
    sam.add_edge(u, north, fwd, 0);
    const auto nw = sam.add_node(NodeKind::changepoint, 0, 50);
    const auto l = sam.add_edge(u, nw, left, 0);     // correct left
    const auto t = sam.add_edge(u, west, right, 0);  // wrong, but left is taken in slot 0
    EXPECT_EQ(correct_turn_sides(sam, 0.35), 0u);
    EXPECT_EQ(sam.edge(t).behaviour, right);
    EXPECT_EQ(sam.edge(l).behaviour, left);
}

TEST_F(Turns, TakenInTheOtherSlotDoesNotBlock) {
    sam.add_edge(u, north, fwd, 0);
    sam.add_edge(u, east, left, 1);  // heading south, east is left: correct
    const auto t = sam.add_edge(u, west, right, 0);
    EXPECT_EQ(correct_turn_sides(sam, 0.35), 1u);
    EXPECT_EQ(sam.edge(t).behaviour, left);
}

TEST_F(Turns, CountsOverAllNodes) {
    sam.add_edge(u, north, fwd, 0);
    const auto t = sam.add_edge(u, west, right, 0);
    // Node east (200, 100) heading east (to x = 300); north of it is its left.
    const auto far = sam.add_node(NodeKind::changepoint, 300, 100);
    const auto up = sam.add_node(NodeKind::changepoint, 200, 0);
    sam.add_edge(east, far, fwd, 0);
    const auto t2 = sam.add_edge(east, up, right, 0);
    EXPECT_EQ(correct_turn_sides(sam, 0.35), 2u);
    EXPECT_EQ(sam.edge(t).behaviour, left);
    EXPECT_EQ(sam.edge(t2).behaviour, left);
}

TEST(TurnSides, NeedsTheDecisionNames) {
    Sam s(BehaviourSet({"a", "b"}, {1, 0}));
    const auto u = s.add_node(NodeKind::changepoint, 0, 0), v = s.add_node(NodeKind::changepoint, 10, 0);
    const auto e = s.add_edge(u, v, 0, 0);
    EXPECT_EQ(correct_turn_sides(s, 0.35), 0u);
    EXPECT_EQ(s.edge(e).behaviour, 0);
}

// ---------------------------------------------------------------------------------------------
// drop_isolated_changepoints

TEST(DropIsolated, RemovesOnlyChangepointsWithoutEdges) {
    Sam s(BehaviourSet::decision());
    s.props().image = "map.png";
    const auto a = s.add_node(NodeKind::changepoint, 10, 10, "a");
    s.add_node(NodeKind::changepoint, 20, 20, "iso1");
    const auto b = s.add_node(NodeKind::changepoint, 30, 30, "b");
    s.add_node(NodeKind::destination, 40, 40, "dest");
    const auto c = s.add_node(NodeKind::changepoint, 50, 50, "c");
    s.add_node(NodeKind::changepoint, 60, 60, "iso2");
    const auto d = s.add_node(NodeKind::destination, 70, 70, "d");
    const auto loop = s.add_node(NodeKind::changepoint, 80, 80, "loop");
    s.add_edge(a, b, 1, 0, "ab");    // b has only an in-edge
    s.add_edge(c, d, 2, 1, "cd");    // c has only an out-edge
    s.add_edge(loop, loop, 0, 1, "ll");

    EXPECT_EQ(drop_isolated_changepoints(s), 2u);
    EXPECT_EQ(s.num_nodes(), 6u);
    EXPECT_FALSE(s.find_node("iso1"));
    EXPECT_FALSE(s.find_node("iso2"));
    for (const char* id : {"a", "b", "dest", "c", "d", "loop"}) EXPECT_TRUE(s.find_node(id)) << id;
    EXPECT_EQ(s.node(*s.find_node("dest")).kind, NodeKind::destination);
    EXPECT_EQ(s.node(*s.find_node("c")).x, 50);
    EXPECT_EQ(s.node(*s.find_node("c")).y, 50);
    EXPECT_EQ(s.props().image, "map.png");

    ASSERT_EQ(s.num_edges(), 3u);
    const auto ab = s.find_edge(*s.find_node("a"), *s.find_node("b"));
    ASSERT_TRUE(ab);
    EXPECT_EQ(s.edge(*ab).id, "ab");
    EXPECT_EQ(s.edge(*ab).behaviour, 1);
    EXPECT_EQ(s.edge(*ab).slot, 0);
    const auto cd = s.find_edge(*s.find_node("c"), *s.find_node("d"));
    ASSERT_TRUE(cd);
    EXPECT_EQ(s.edge(*cd).id, "cd");
    EXPECT_EQ(s.edge(*cd).behaviour, 2);
    EXPECT_EQ(s.edge(*cd).slot, 1);
    EXPECT_TRUE(s.find_edge(*s.find_node("loop"), *s.find_node("loop")));

    EXPECT_EQ(drop_isolated_changepoints(s), 0u);
    EXPECT_EQ(s.num_nodes(), 6u);
    EXPECT_EQ(s.num_edges(), 3u);
}

TEST(DropIsolated, NothingToDropLeavesTheSamAlone) {
    Sam s(BehaviourSet::decision());
    const auto a = s.add_node(NodeKind::changepoint, 1, 2, "a");
    s.add_node(NodeKind::destination, 3, 4, "lonely-destination");
    const auto b = s.add_node(NodeKind::changepoint, 5, 6, "b");
    s.add_edge(a, b, 1, 0, "e");
    EXPECT_EQ(drop_isolated_changepoints(s), 0u);
    EXPECT_EQ(s.num_nodes(), 3u);
    EXPECT_EQ(s.node(1).id, "lonely-destination");
    EXPECT_EQ(s.num_edges(), 1u);
}

TEST(DropIsolated, EmptySam) {
    Sam s;
    EXPECT_EQ(drop_isolated_changepoints(s), 0u);
    EXPECT_EQ(s.num_nodes(), 0u);
}

// ---------------------------------------------------------------------------------------------
// complete_corridors

// Two junction arms, a at x = 50 and b at x = 300 on y = 100, each with a go-forward edge away
// from the other in slot 0 (to w and z): their slot 1 faces the other down an empty corridor.
class Corridors : public ::testing::Test {
protected:
    void SetUp() override {
        a = s.add_node(NodeKind::changepoint, 50, 100, "a");
        b = s.add_node(NodeKind::changepoint, 300, 100, "b");
        const auto w = s.add_node(NodeKind::changepoint, 10, 100, "w");
        const auto z = s.add_node(NodeKind::changepoint, 340, 100, "z");
        s.add_edge(a, w, fwd, 0, "aw");
        s.add_edge(w, a, fwd, 0, "wa");
        s.add_edge(b, z, fwd, 0, "bz");
        s.add_edge(z, b, fwd, 0, "zb");
    }
    std::size_t run(const cv::Mat& m, const CorridorOptions& o = {}) { return complete_corridors(s, FreeSpace(m), o); }
    bool joined(NodeId u, NodeId v) const { return s.find_edge(u, v).has_value(); }
    Sam s{BehaviourSet::decision()};
    const int fwd = 1;
    NodeId a{}, b{};
    cv::Mat map = paper(400, 200);
};

TEST_F(Corridors, FacingArmsAreJoinedBothWaysInTheirOpenSlots) {
    EXPECT_EQ(run(map), 2u);
    const auto ab = s.find_edge(a, b), ba = s.find_edge(b, a);
    ASSERT_TRUE(ab && ba);
    EXPECT_EQ(s.edge(*ab).behaviour, fwd);
    EXPECT_EQ(s.edge(*ab).slot, 1);
    EXPECT_EQ(s.edge(*ba).behaviour, fwd);
    EXPECT_EQ(s.edge(*ba).slot, 1);
    EXPECT_EQ(s.edge(*ab).id, "c0");
    EXPECT_EQ(s.edge(*ba).id, "c0r");
    EXPECT_EQ(run(map), 0u);  // both slots now have their go-forward edge
}

TEST_F(Corridors, AWallAcrossTheCorridorBlocks) {
    cv::line(map, {175, 0}, {175, 199}, cv::Scalar(0), 1);
    EXPECT_EQ(run(map), 0u);
    EXPECT_FALSE(joined(a, b));
}

TEST_F(Corridors, InkByAnEndDoesNotCount) {
    cv::line(map, {54, 90}, {54, 110}, cv::Scalar(0), 1);  // 4 px from a, inside end_skip_px
    CorridorOptions o;
    o.end_skip_px = 0;
    EXPECT_EQ(run(map, o), 0u);
    EXPECT_EQ(run(map), 2u);
}

TEST_F(Corridors, ANodeOnTheLineTakesItsPlace) {
    s.add_node(NodeKind::changepoint, 175, 105, "m");  // 5 px off the line
    EXPECT_EQ(run(map), 0u);
    CorridorOptions o;
    o.node_clearance_px = 4;
    EXPECT_EQ(run(map, o), 2u);
}

TEST_F(Corridors, ASlotWithAGoForwardEdgeIsTaken) {
    const auto q = s.add_node(NodeKind::changepoint, 50, 10, "q");
    s.add_edge(a, q, fwd, 1, "aq");  // a's slot 1 already goes forward (north)
    EXPECT_EQ(run(map), 0u);
}

TEST_F(Corridors, HeadingsMustFaceEachOther) {
    // b and z move 150 px down: the line a -> b is 31 degrees off a's heading and b's.
    s.node(b).y = 250;
    s.node(*s.find_node("z")).y = 250;
    CorridorOptions o;
    o.max_angle_deg = 30;
    EXPECT_EQ(run(paper(400, 300), o), 0u);
    o.max_angle_deg = 35;
    EXPECT_EQ(run(paper(400, 300), o), 2u);
}

TEST_F(Corridors, AHeadingFromTurnsAlone) {
    // c's only edge is a turn-left to the north in slot 0: heading east (left of east is north).
    Sam t(BehaviourSet::decision());
    const auto c = t.add_node(NodeKind::changepoint, 50, 100, "c");
    const auto n = t.add_node(NodeKind::changepoint, 50, 60, "n");
    const auto d = t.add_node(NodeKind::destination, 300, 100, "d");
    t.add_edge(c, n, 0, 0, "cn");
    t.add_edge(n, c, 2, 0, "nc");
    EXPECT_EQ(complete_corridors(t, FreeSpace(map)), 2u);
    const auto cd = t.find_edge(c, d);
    ASSERT_TRUE(cd);
    EXPECT_EQ(t.edge(*cd).slot, 0);
    ASSERT_TRUE(t.find_edge(d, c));
    // A destination with an edge already, or a changepoint without any, takes no part.
    Sam u(BehaviourSet::decision());
    u.add_node(NodeKind::changepoint, 50, 100, "lonely");
    u.add_node(NodeKind::destination, 300, 100, "d");
    EXPECT_EQ(complete_corridors(u, FreeSpace(map)), 0u);
}

TEST_F(Corridors, ShortestPairFirst) {
    // A third corridor between them, c -> e at y = 140 (slot 0 east at c, west at e): e faces b
    // (72 px) and c faces a (155 px), so the two short pairs are joined and a -> b (250 px) not.
    const auto c = s.add_node(NodeKind::changepoint, 200, 140, "c");
    const auto e = s.add_node(NodeKind::changepoint, 240, 140, "e");
    s.add_edge(c, e, fwd, 0, "ce");
    s.add_edge(e, c, fwd, 0, "ec");
    EXPECT_EQ(run(map), 4u);
    EXPECT_TRUE(joined(a, c));
    EXPECT_TRUE(joined(e, b));
    EXPECT_FALSE(joined(a, b));
    EXPECT_EQ(s.edge(*s.find_edge(b, e)).id, "c0");  // the shorter pair first (from the lower index)
}

TEST_F(Corridors, RejectsBadOptionsAndNeedsAMap) {
    CorridorOptions o;
    o.max_angle_deg = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(run(map, o), std::invalid_argument);
    EXPECT_EQ(complete_corridors(s, FreeSpace()), 0u);
}

// ---------------------------------------------------------------------------------------------

TEST(RefineDefaults, SatelliteHasNoFreeSpaceCheck) {
    EXPECT_EQ(refine_defaults("satellite").max_detour, 0.0);
    EXPECT_FALSE(refine_defaults("satellite").drop_isolated);
    EXPECT_GT(refine_defaults("sketch").max_detour, 0.0);
    EXPECT_GT(refine_defaults("floorplan").max_detour, 0.0);
    EXPECT_FALSE(refine_defaults("sketch").turn_sides);  // measured neutral: opt-in
    EXPECT_TRUE(refine_defaults("sketch").drop_isolated);
    EXPECT_TRUE(refine_defaults("sketch").corridors);
    EXPECT_FALSE(refine_defaults("satellite").corridors);
    // Floor-plans: only walls are ink (door swings and hatching are lighter).
    EXPECT_LT(refine_defaults("floorplan").space.ink_threshold, refine_defaults("sketch").space.ink_threshold);
}
