// Tests of sam::osm::sam_from_mask (road mask -> SAM) and `sam-annotate from-mask`: hand-made
// masks with known structure, and the generated satellite maps, whose free-space masks and
// exact SAMs lib/synth gives, scored with lib/eval (end-to-end, 50 px).
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sam/error.hpp"
#include "sam/eval/evaluate.hpp"
#include "sam/graph/geometry.hpp"
#include "sam/graph/ops.hpp"
#include "sam/graph/validate.hpp"
#include "sam/io/graphml.hpp"
#include "sam/osm/from_mask.hpp"
#include "sam/synth/dataset.hpp"
#include "sam_test_paths.hpp"

namespace fs = std::filesystem;
using namespace sam;

namespace {

std::string tool() {
    return std::string(sam::test::tools_dir) + "/sam-annotate/sam-annotate";
}

fs::path temp_dir() {
    const fs::path d = fs::path(sam::test::binary_dir) / "tests" / "osm" / "tmp" /
                       ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

struct RunResult {
    int code = -1;
    std::string err;
};

RunResult run(const std::string& cmd, const fs::path& dir) {
    const fs::path err = dir / "stderr.txt";
    const int status = std::system((cmd + " 2> '" + err.string() + "'").c_str());
    RunResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream in(err);
    std::stringstream ss;
    ss << in.rdbuf();
    r.err = ss.str();
    return r;
}

std::string q(const fs::path& p) {
    return "'" + p.string() + "'";
}

std::size_t count_kind(const Sam& sam, NodeKind kind) {
    std::size_t n = 0;
    for (auto v : sam.nodes()) n += sam.node(v).kind == kind;
    return n;
}

// A plus-shaped crossroad of 14 px roads, arms leaving the image on all four sides, and a
// dead-end spur: 4 + 3 changepoints, 4 exits + 1 dead end.
cv::Mat cross_mask() {
    cv::Mat m(300, 400, CV_8UC1, cv::Scalar(0));
    cv::rectangle(m, cv::Rect(0, 143, 400, 14), cv::Scalar(255), cv::FILLED);   // west-east at y = 150
    cv::rectangle(m, cv::Rect(193, 0, 14, 300), cv::Scalar(255), cv::FILLED);   // north-south at x = 200
    cv::rectangle(m, cv::Rect(300, 150, 14, 100), cv::Scalar(255), cv::FILLED);  // spur south at x = 307, to y = 250
    return m;
}

TEST(FromMask, CrossroadAndTFollowTheReferencePattern) {
    osm::FromMaskStats st;
    const Sam sam = osm::sam_from_mask(cross_mask(), {}, &st);
    EXPECT_TRUE(validate(sam).valid()) << validate(sam).to_text();
    EXPECT_NEAR(st.road_width_px, 14.0, 1.5);
    EXPECT_EQ(st.junctions, 2u);
    EXPECT_EQ(st.exits, 4u);
    EXPECT_EQ(st.dead_ends, 1u);
    EXPECT_EQ(count_kind(sam, NodeKind::changepoint), 7u);
    EXPECT_EQ(count_kind(sam, NodeKind::destination), 5u);
    EXPECT_EQ(sam.props().map_type, "satellite");
    EXPECT_EQ(sam.props().image_width, 400);
    EXPECT_EQ(sam.props().image_height, 300);
    // Arm nodes of the crossroad: node_k x width from (200, 150).
    const double want = osm::FromMaskOptions{}.node_k * st.road_width_px;
    int arms = 0;
    for (auto v : sam.nodes()) {
        const auto& n = sam.node(v);
        if (n.kind != NodeKind::changepoint) continue;
        const double d = std::hypot(n.x - 200.0, n.y - 150.0);
        if (d < 40) {
            ++arms;
            EXPECT_NEAR(d, want, 3.0);
        }
    }
    EXPECT_EQ(arms, 4);
    // Cluster edges agree with the geometry; every edge has its reverse.
    const auto& set = sam.behaviours();
    for (auto e : sam.edges()) {
        const auto& a = sam.node(sam.source(e));
        const auto& b = sam.node(sam.target(e));
        EXPECT_TRUE(sam.find_edge(sam.target(e), sam.source(e)).has_value());
        if (std::hypot(a.x - b.x, a.y - b.y) > 30 || a.kind != NodeKind::changepoint || b.kind != NodeKind::changepoint)
            continue;
        const double t = turn_angle_deg(a.x, a.y, 200.0, 150.0, b.x, b.y);
        if (std::hypot(a.x - 200.0, a.y - 150.0) > 40) continue;  // the T cluster
        const std::string beh = set.name(sam.edge(e).behaviour);
        if (t > 45) EXPECT_EQ(beh, "turn-left");
        else if (t < -45) EXPECT_EQ(beh, "turn-right");
        else EXPECT_EQ(beh, "go-forward");
    }
}

// Free space given: the arm offsets come from the corridor between the walls (40 px wide
// around the cross's 14 px roads), not from the mask's width.
TEST(FromMask, FreeSpaceSetsTheArmOffsets) {
    const cv::Mat mask = cross_mask();
    cv::Mat free(mask.size(), CV_8UC1, cv::Scalar(0));
    cv::rectangle(free, cv::Rect(0, 130, 400, 40), cv::Scalar(255), cv::FILLED);
    cv::rectangle(free, cv::Rect(180, 0, 40, 300), cv::Scalar(255), cv::FILLED);
    cv::rectangle(free, cv::Rect(287, 150, 40, 100), cv::Scalar(255), cv::FILLED);
    osm::FromMaskOptions o;
    o.node_k = 0.9;
    o.free_space = free;
    osm::FromMaskStats st;
    const Sam sam = osm::sam_from_mask(mask, o, &st);
    EXPECT_TRUE(validate(sam).valid()) << validate(sam).to_text();
    EXPECT_NEAR(st.road_width_px, 14.0, 1.5);  // the mask's width still drives the cleaning
    EXPECT_NEAR(st.arm_width_px, 40.0, 4.0);
    int arms = 0;
    for (auto v : sam.nodes()) {
        const auto& n = sam.node(v);
        if (n.kind != NodeKind::changepoint) continue;
        const double d = std::hypot(n.x - 200.0, n.y - 150.0);
        if (d < 60) {
            ++arms;
            EXPECT_NEAR(d, 0.9 * 40.0, 4.0);
        }
    }
    EXPECT_EQ(arms, 4);
    o.free_space = cv::Mat(10, 10, CV_8UC1, cv::Scalar(255));
    EXPECT_THROW(osm::sam_from_mask(mask, o), std::invalid_argument);
}

// Destinations given: the SAM is the part of the network they span. On the cross mask, the
// west, north and east exits are destinations; the south arm and the spur lead to no
// destination and go, so the crossroad is a T (3 arm changepoints) and the spur's T goes.
TEST(FromMask, DestinationsKeepThePartTheySpan) {
    osm::FromMaskOptions o;
    o.destinations = {{4, 150}, {200, 3}, {396, 151}};
    osm::FromMaskStats st;
    const Sam sam = osm::sam_from_mask(cross_mask(), o, &st);
    EXPECT_TRUE(validate(sam).valid()) << validate(sam).to_text();
    EXPECT_EQ(st.destinations_at_ends, 3u);
    EXPECT_EQ(st.destinations_on_roads, 0u);
    EXPECT_EQ(count_kind(sam, NodeKind::destination), 3u);
    EXPECT_EQ(count_kind(sam, NodeKind::changepoint), 3u);
    EXPECT_EQ(st.junctions, 1u);
    for (auto v : sam.nodes()) {
        const auto& n = sam.node(v);
        EXPECT_LT(n.y, 170) << "nothing of the south arm or the spur is left";
        if (n.kind == NodeKind::destination) {  // at the destinations given
            double best = 1e9;
            for (const auto& d : o.destinations) best = std::min(best, std::hypot(n.x - d.x, n.y - d.y));
            EXPECT_LT(best, 0.5);
        }
    }
}

// A destination on a road cuts it (the side beyond, leading to no destination, goes); one
// far from every road is left out and counted.
TEST(FromMask, DestinationOnARoadCutsItAndAFarOneIsLeftOut) {
    osm::FromMaskOptions o;
    o.destinations = {{100, 152}, {200, 3}, {396, 151}, {60, 40}};
    osm::FromMaskStats st;
    const Sam sam = osm::sam_from_mask(cross_mask(), o, &st);
    EXPECT_TRUE(validate(sam).valid()) << validate(sam).to_text();
    EXPECT_EQ(st.destinations_at_ends, 2u);
    EXPECT_EQ(st.destinations_on_roads, 1u);
    EXPECT_EQ(st.destinations_unsnapped, 1u);
    EXPECT_EQ(count_kind(sam, NodeKind::destination), 3u);
    for (auto v : sam.nodes()) EXPECT_GT(sam.node(v).x, 95) << "the west arm beyond (100, 152) is cut off";
    // Without destinations the same mask keeps everything (the test above's pattern).
    const Sam all = osm::sam_from_mask(cross_mask());
    EXPECT_EQ(count_kind(all, NodeKind::destination), 5u);
}

// A corridor (dead ends at x 27 and 373, y 100) and, through a door, a room below it whose
// mask holds a stray fragment of road (y 220, x 177-223): a floor-plan road read's scan
// clutter. The room's destination at (228, 220) snaps to the fragment's end, but nothing else
// holds the fragment, so it is pruned back to a bare node (issue 15: freiburg_building79's
// destinations at x 173, 225 and 259 went so, silently, counted "at road ends"). It must be
// joined through the free space (the door) to the corridor, or, without free space, be
// counted as left out.
cv::Mat corridor_and_room_mask() {
    cv::Mat m(300, 400, CV_8UC1, cv::Scalar(0));
    cv::rectangle(m, cv::Rect(20, 93, 360, 14), cv::Scalar(255), cv::FILLED);   // corridor
    cv::rectangle(m, cv::Rect(170, 213, 60, 14), cv::Scalar(255), cv::FILLED);  // the fragment in the room
    return m;
}

cv::Mat corridor_and_room_free_space() {
    cv::Mat f(300, 400, CV_8UC1, cv::Scalar(0));
    cv::rectangle(f, cv::Rect(10, 80, 380, 40), cv::Scalar(255), cv::FILLED);    // corridor, y 80-119
    cv::rectangle(f, cv::Rect(195, 120, 10, 30), cv::Scalar(255), cv::FILLED);   // door
    cv::rectangle(f, cv::Rect(150, 150, 100, 100), cv::Scalar(255), cv::FILLED); // room, y 150-249
    return f;
}

TEST(FromMask, DestinationAloneOnAFragmentIsJoinedThroughTheFreeSpace) {
    osm::FromMaskOptions o;
    o.destinations = {{25, 100}, {228, 220}, {375, 100}};
    o.free_space = corridor_and_room_free_space();
    osm::FromMaskStats st;
    const Sam sam = osm::sam_from_mask(corridor_and_room_mask(), o, &st);
    EXPECT_TRUE(validate(sam).valid()) << validate(sam).to_text();
    EXPECT_EQ(count_kind(sam, NodeKind::destination), 3u) << "every destination given is in the SAM";
    EXPECT_EQ(st.destinations_at_ends, 2u);
    EXPECT_EQ(st.destinations_by_spur, 1u) << "the room's destination joins the corridor by a spur";
    EXPECT_EQ(st.destinations_isolated, 0u);
    EXPECT_EQ(st.destinations_unsnapped, 0u);
    const auto p = pieces(sam);
    EXPECT_EQ(p.count, 1u);
    EXPECT_EQ(p.lone_destinations, 0u);
    bool room = false;
    for (auto v : sam.nodes()) {
        const auto& n = sam.node(v);
        if (n.kind == NodeKind::destination && std::hypot(n.x - 228, n.y - 220) < 0.5) room = true;
        if (n.kind != NodeKind::destination) {
            EXPECT_LT(n.y, 200) << "nothing of the fragment is left";
        }
    }
    EXPECT_TRUE(room) << "the room's destination stays where it was given";
}

TEST(FromMask, DestinationAloneOnAFragmentWithoutFreeSpaceIsCountedAsLeftOut) {
    osm::FromMaskOptions o;
    o.destinations = {{25, 100}, {228, 220}, {375, 100}};
    osm::FromMaskStats st;
    const Sam sam = osm::sam_from_mask(corridor_and_room_mask(), o, &st);
    EXPECT_TRUE(validate(sam).valid()) << validate(sam).to_text();
    EXPECT_EQ(count_kind(sam, NodeKind::destination), 2u);
    EXPECT_EQ(st.destinations_at_ends, 2u) << "the stats count only the destinations the SAM holds";
    EXPECT_EQ(st.destinations_isolated, 1u);
    EXPECT_EQ(st.destinations_at_ends + st.destinations_on_roads + st.destinations_by_spur + st.destinations_unsnapped +
                  st.destinations_isolated,
              o.destinations.size());
}

// A west-east road of 10 px broken by a 24 px gap (x 190-213, as a tree-lined road's mask
// breaks), with a dead-end spur north at x 80 that points at nothing. Bridged within 4 road
// widths, the two stubs become one road from exit to exit; not bridged, or where the gap is
// blocked (a wall across it in the free space), they stay two pieces.
cv::Mat broken_road_mask() {
    cv::Mat m(200, 400, CV_8UC1, cv::Scalar(0));
    cv::rectangle(m, cv::Rect(0, 95, 190, 10), cv::Scalar(255), cv::FILLED);
    cv::rectangle(m, cv::Rect(214, 95, 186, 10), cv::Scalar(255), cv::FILLED);
    cv::rectangle(m, cv::Rect(75, 30, 10, 65), cv::Scalar(255), cv::FILLED);
    return m;
}

TEST(FromMask, GapsInARoadAreBridgedWhenNothingBlocksThem) {
    osm::FromMaskOptions o;
    o.road_width_px = 10;
    osm::FromMaskStats st;
    const Sam broken = osm::sam_from_mask(broken_road_mask(), o, &st);
    EXPECT_EQ(st.bridged_gaps, 0u) << "off by default";
    EXPECT_EQ(pieces(broken).count, 2u);

    o.bridge_gap_k = 4;
    const Sam joined = osm::sam_from_mask(broken_road_mask(), o, &st);
    EXPECT_TRUE(validate(joined).valid()) << validate(joined).to_text();
    EXPECT_EQ(st.bridged_gaps, 2u) << "each stub's end reaches the other";
    EXPECT_EQ(pieces(joined).count, 1u);
    EXPECT_EQ(count_kind(joined, NodeKind::destination), 3u) << "two exits and the spur's dead end";
    for (auto v : joined.nodes()) {
        const auto& n = joined.node(v);
        if (n.kind == NodeKind::destination && n.y > 50) {
            EXPECT_TRUE(n.x < 10 || n.x > 390) << "no dead end is left at the gap: " << n.x << ", " << n.y;
        }
    }

    o.bridge_gap_k = 2;  // 20 px: the gap is longer
    (void)osm::sam_from_mask(broken_road_mask(), o, &st);
    EXPECT_EQ(st.bridged_gaps, 0u);

    // A wall across the gap (not free space) blocks the join; free space elsewhere.
    o.bridge_gap_k = 4;
    o.free_space = cv::Mat(200, 400, CV_8UC1, cv::Scalar(255));
    cv::line(o.free_space, {201, 60}, {201, 140}, cv::Scalar(0), 3);
    (void)osm::sam_from_mask(broken_road_mask(), o, &st);
    EXPECT_EQ(st.bridged_gaps, 0u);
    o.bridge_through = cv::Mat(200, 400, CV_8UC1, cv::Scalar(255));  // given, it is what counts
    (void)osm::sam_from_mask(broken_road_mask(), o, &st);
    EXPECT_EQ(st.bridged_gaps, 2u);
    o.bridge_gap_k = -1;
    EXPECT_THROW(osm::sam_from_mask(broken_road_mask(), o), std::invalid_argument);
}

TEST(FromMask, CornerGetsTwoNodesAndNoiseIsCleaned) {
    cv::Mat m(300, 300, CV_8UC1, cv::Scalar(0));
    cv::rectangle(m, cv::Rect(0, 93, 207, 14), cv::Scalar(255), cv::FILLED);  // from the west to (200, 100)
    cv::rectangle(m, cv::Rect(193, 93, 14, 207), cv::Scalar(255), cv::FILLED);  // then south to the border
    cv::circle(m, {60, 240}, 3, cv::Scalar(255), cv::FILLED);                  // a speck: dropped
    cv::circle(m, {100, 100}, 4, cv::Scalar(0), cv::FILLED);                   // a hole: filled
    osm::FromMaskStats st;
    const Sam sam = osm::sam_from_mask(m, {}, &st);
    EXPECT_TRUE(validate(sam).valid()) << validate(sam).to_text();
    EXPECT_EQ(st.corners, 1u);
    EXPECT_EQ(st.junctions, 0u);
    EXPECT_EQ(st.exits, 2u);
    EXPECT_EQ(count_kind(sam, NodeKind::changepoint), 2u);
    EXPECT_EQ(count_kind(sam, NodeKind::destination), 2u);
    EXPECT_GE(st.dropped_components, 1u);
    EXPECT_GE(st.filled_holes, 1u);
    // The corner's two nodes are joined by a turn each way.
    std::size_t turns = 0;
    for (auto e : sam.edges()) turns += sam.behaviours().name(sam.edge(e).behaviour) != "go-forward";
    EXPECT_EQ(turns, 2u);
}

// Narrow (7 px) diagonal roads: Zhang-Suen leaves staircases and splits the crossroad's
// skeleton into two junctions; both are repaired (one junction, 4 arm changepoints at the
// crossing). The NE-SW road leaves through the image's top-right corner: one exit there.
TEST(FromMask, NarrowDiagonalCrossroadIsOneJunction) {
    cv::Mat m(300, 300, CV_8UC1, cv::Scalar(0));
    cv::line(m, {0, 0}, {299, 299}, cv::Scalar(255), 7);
    cv::line(m, {299, 0}, {0, 299}, cv::Scalar(255), 7);
    osm::FromMaskStats st;
    const Sam sam = osm::sam_from_mask(m, {}, &st);
    EXPECT_TRUE(validate(sam).valid()) << validate(sam).to_text();
    EXPECT_EQ(st.junctions, 1u);
    EXPECT_EQ(st.corners, 0u);
    EXPECT_EQ(st.exits, 4u);
    EXPECT_EQ(count_kind(sam, NodeKind::changepoint), 4u);
    EXPECT_EQ(count_kind(sam, NodeKind::destination), 4u);
    for (auto v : sam.nodes()) {
        const auto& n = sam.node(v);
        if (n.kind == NodeKind::changepoint) {
            EXPECT_LT(std::hypot(n.x - 150.0, n.y - 150.0), 25.0) << n.x << "," << n.y;
        }
    }
}

TEST(FromMask, EmptyMaskIsAnError) {
    EXPECT_THROW(osm::sam_from_mask(cv::Mat(50, 50, CV_8UC1, cv::Scalar(0))), Error);
    osm::FromMaskOptions bad;
    bad.node_k = -1;
    EXPECT_THROW(osm::sam_from_mask(cross_mask(), bad), std::invalid_argument);
}

struct SeedScore {
    eval::TaskCounts counts;
};

eval::TaskCounts score_seeds(std::uint64_t first, int n, bool print) {
    eval::TaskCounts total;
    for (int i = 0; i < n; ++i) {
        const std::uint64_t seed = first + static_cast<std::uint64_t>(i);
        const auto map = synth::generate_map(synth::MapType::satellite, seed);
        const Sam pred = osm::sam_from_mask(map.rendering.free_mask);
        EXPECT_TRUE(validate(pred).valid()) << "seed " << seed << ": " << validate(pred).to_text();
        const auto ev = eval::evaluate(pred, map.rendering.gt.sam);
        EXPECT_EQ(ev.radius, 50.0);
        total += ev.counts;
        if (print) {
            const auto& c = ev.counts;
            std::cout << "seed " << seed << ": A " << c.nodes.precision() << " / " << c.nodes.recall() << "  B "
                      << c.edges.precision() << " / " << c.edges.recall() << "  C " << c.behaviours.precision() << " / "
                      << c.behaviours.recall() << "  dest " << c.destinations.precision() << " / "
                      << c.destinations.recall() << "\n";
        }
    }
    if (print) {
        const auto& c = total;
        std::cout << "total: A " << c.nodes.precision() << " / " << c.nodes.recall() << " (" << c.nodes.annotated
                  << ")  B " << c.edges.precision() << " / " << c.edges.recall() << " (" << c.edges.annotated << ")  C "
                  << c.behaviours.precision() << " / " << c.behaviours.recall() << "  dest "
                  << c.destinations.precision() << " / " << c.destinations.recall() << "\n";
    }
    return total;
}

// Generated satellite maps: the SAM from the free-space mask alone against the generator's.
// Bounds: what the 5 seeds reach (docs/osm.md), minus 0.02-0.03.
TEST(FromMaskSynth, GeneratedSatelliteMapsFromTheMaskAlone) {
    const auto c = score_seeds(100000, 5, true);
    // Measured 2026-12-14: A 0.996 / 0.996, B 0.992 / 0.993, C 0.992 / 0.993
    // (2026-12-13, before staircase thinning and crossroad merging: A 0.926 / 0.995,
    // B 0.895 / 0.907, C 0.867 / 0.879).
    EXPECT_GE(c.nodes.precision(), 0.97);
    EXPECT_GE(c.nodes.recall(), 0.97);
    EXPECT_GE(c.edges.precision(), 0.97);
    EXPECT_GE(c.edges.recall(), 0.97);
    EXPECT_GE(c.behaviours.precision(), 0.97);
    EXPECT_GE(c.behaviours.recall(), 0.97);
}

// The measurement of docs/osm.md on 20 validation seeds (slow; run with
// --gtest_also_run_disabled_tests).
TEST(FromMaskSynth, DISABLED_TwentyValidationSeeds) {
    score_seeds(100000, 20, true);
}

// Writes image, mask, ground truth and prediction of SAM_FROM_MASK_DUMP_SEED into
// SAM_FROM_MASK_DUMP_DIR, for looking at with sam-annotate draw --diff.
TEST(FromMaskSynth, DISABLED_Dump) {
    const char* dir = std::getenv("SAM_FROM_MASK_DUMP_DIR");
    const char* seed = std::getenv("SAM_FROM_MASK_DUMP_SEED");
    if (!dir || !seed) GTEST_SKIP();
    const auto map = synth::generate_map(synth::MapType::satellite, std::stoull(seed));
    const fs::path d(dir);
    cv::imwrite((d / "image.png").string(), map.rendering.image);
    cv::imwrite((d / "mask.png").string(), map.rendering.free_mask);
    io::write_graphml(map.rendering.gt.sam, (d / "gt.graphml").string());
    io::write_graphml(osm::sam_from_mask(map.rendering.free_mask), (d / "pred.graphml").string());
}

TEST(FromMaskSynth, Deterministic) {
    const auto map = synth::generate_map(synth::MapType::satellite, 100003);
    EXPECT_EQ(io::to_graphml(osm::sam_from_mask(map.rendering.free_mask)),
              io::to_graphml(osm::sam_from_mask(map.rendering.free_mask)));
}

TEST(FromMaskCli, WritesValidGraphmlAndFailsCleanly) {
    const fs::path dir = temp_dir();
    const cv::Mat mask = cross_mask();
    cv::Mat image;
    cv::cvtColor(mask, image, cv::COLOR_GRAY2BGR);
    cv::imwrite((dir / "map.png").string(), image);
    cv::imwrite((dir / "mask.png").string(), mask);
    const fs::path out = dir / "out.graphml";
    auto r = run(tool() + " from-mask " + q(dir / "map.png") + " " + q(dir / "mask.png") + " -o " + q(out), dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const Sam sam = io::read_graphml(out.string());
    EXPECT_EQ(sam.props().image, "map.png");
    EXPECT_EQ(count_kind(sam, NodeKind::changepoint), 7u);
    EXPECT_TRUE(validate(sam).valid());
    // Existing output without --overwrite: exit 1; stdout works.
    r = run(tool() + " from-mask " + q(dir / "map.png") + " " + q(dir / "mask.png") + " -o " + q(out), dir);
    EXPECT_EQ(r.code, 1);
    r = run(tool() + " from-mask " + q(dir / "map.png") + " " + q(dir / "mask.png") + " > " + q(dir / "stdout.graphml"),
            dir);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(io::read_graphml((dir / "stdout.graphml").string()).num_nodes(), sam.num_nodes());
    // An empty mask: exit 1, message naming the mask, no output file.
    cv::imwrite((dir / "empty.png").string(), cv::Mat(300, 400, CV_8UC1, cv::Scalar(0)));
    const fs::path out2 = dir / "none.graphml";
    r = run(tool() + " from-mask " + q(dir / "map.png") + " " + q(dir / "empty.png") + " -o " + q(out2), dir);
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("sam-annotate: error: " + (dir / "empty.png").string() + ": "), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out2));
    // Size mismatch: exit 1; missing file: exit 1; bad option: exit 2.
    cv::imwrite((dir / "small.png").string(), cv::Mat(30, 40, CV_8UC1, cv::Scalar(255)));
    r = run(tool() + " from-mask " + q(dir / "map.png") + " " + q(dir / "small.png") + " -o " + q(out2), dir);
    EXPECT_EQ(r.code, 1);
    EXPECT_FALSE(fs::exists(out2));
    r = run(tool() + " from-mask " + q(dir / "map.png") + " " + q(dir / "missing.png") + " -o " + q(out2), dir);
    EXPECT_EQ(r.code, 1);
    r = run(tool() + " from-mask " + q(dir / "map.png") + " " + q(dir / "mask.png") + " --road-width wide -o " + q(out2),
            dir);
    EXPECT_EQ(r.code, 2);
    EXPECT_FALSE(fs::exists(out2));
    r = run(tool() + " from-mask " + q(dir / "map.png") + " " + q(dir / "mask.png") + " --bridge-gap -1 -o " + q(out2), dir);
    EXPECT_EQ(r.code, 2);
    EXPECT_FALSE(fs::exists(out2));
    // --bridge-gap joins a broken road (FromMask.GapsInARoadAreBridgedWhenNothingBlocksThem).
    cv::imwrite((dir / "broken.png").string(), broken_road_mask());
    cv::imwrite((dir / "broken_map.png").string(), broken_road_mask());
    for (const char* k : {"0", "4"}) {
        const fs::path o = dir / (std::string("bridged_") + k + ".graphml");
        r = run(tool() + " from-mask " + q(dir / "broken_map.png") + " " + q(dir / "broken.png") + " --road-width 10 --bridge-gap " +
                    k + " -o " + q(o),
                dir);
        ASSERT_EQ(r.code, 0) << r.err;
        EXPECT_EQ(pieces(io::read_graphml(o.string())).count, std::string(k) == "0" ? 2u : 1u) << k;
    }
}

}  // namespace
