// Ground truth derived from generated worlds: validity, behaviours vs geometry, slots.
#include <cmath>

#include <gtest/gtest.h>

#include "sam/graph/geometry.hpp"
#include "sam/graph/validate.hpp"
#include "sam/synth/dataset.hpp"

namespace {

using sam::synth::MapType;

constexpr int kSeeds = 30;

class PerType : public ::testing::TestWithParam<MapType> {};

std::string type_name(const ::testing::TestParamInfo<MapType>& info) { return sam::synth::to_string(info.param); }

TEST_P(PerType, EverySamValidates) {
    for (int seed = 0; seed < kSeeds; ++seed) {
        const auto m = sam::synth::generate_map(GetParam(), static_cast<std::uint64_t>(seed));
        const auto report = sam::validate(m.rendering.gt.sam);
        EXPECT_TRUE(report.valid()) << "seed " << seed << "\n" << report.to_text();
        // Generated ground truth is clean: not even the warnings the reference data has.
        EXPECT_EQ(report.warnings(), 0u) << "seed " << seed << "\n" << report.to_text();
        EXPECT_GT(m.rendering.gt.sam.count(sam::NodeKind::changepoint), 3u) << "seed " << seed;
        EXPECT_GT(m.rendering.gt.sam.count(sam::NodeKind::destination), 0u) << "seed " << seed;
    }
}

// Inside a cluster, the turn from the source arm through the cluster centre to the target
// arm must match the behaviour; corridor edges are go-forward.
TEST_P(PerType, BehavioursAgreeWithGeometry) {
    const bool exact = GetParam() != MapType::sketch;  // sketches are warped: signs only
    for (int seed = 0; seed < kSeeds; ++seed) {
        const auto m = sam::synth::generate_map(GetParam(), static_cast<std::uint64_t>(seed));
        const auto& sam = m.rendering.gt.sam;
        const auto edges = sam.edges();
        ASSERT_EQ(edges.size(), m.rendering.gt.via.size());
        int turns = 0;
        for (std::size_t i = 0; i < edges.size(); ++i) {
            const auto& e = sam.edge(edges[i]);
            const auto& s = sam.node(sam.source(edges[i]));
            const auto& d = sam.node(sam.target(edges[i]));
            const auto& via = m.rendering.gt.via[i];
            const std::string name = sam.behaviours().name(e.behaviour);
            if (std::isnan(via.x())) {
                EXPECT_EQ(name, "go-forward") << "seed " << seed << " edge " << e.id;
                continue;
            }
            const double theta = sam::turn_angle_deg(s.x, s.y, via.x(), via.y(), d.x, d.y);
            if (name == "turn-left") {
                EXPECT_GT(theta, exact ? 25.0 : 0.0) << "seed " << seed << " edge " << e.id;
                ++turns;
            } else if (name == "turn-right") {
                EXPECT_LT(theta, exact ? -25.0 : 0.0) << "seed " << seed << " edge " << e.id;
                ++turns;
            } else {
                EXPECT_LT(std::abs(theta), exact ? 50.0 : 80.0) << "seed " << seed << " edge " << e.id;
            }
            if (exact) {
                // The heading slot of an in-cluster edge is the heading towards the centre.
                if (s.kind == sam::NodeKind::changepoint) {
                    EXPECT_EQ(e.slot, sam::synth::heading_slot({via.x() - s.x, via.y() - s.y})) << "seed " << seed << " edge " << e.id;
                }
            }
        }
        EXPECT_GT(turns, 0) << "seed " << seed;
    }
}

INSTANTIATE_TEST_SUITE_P(Synth, PerType, ::testing::Values(MapType::floorplan, MapType::sketch, MapType::satellite), type_name);

TEST(GroundTruth, ReverseOfLeftIsRight) {
    const auto m = sam::synth::generate_map(MapType::floorplan, 7);
    const auto& sam = m.rendering.gt.sam;
    for (auto e : sam.edges()) {
        const auto rev = sam.find_edge(sam.target(e), sam.source(e));
        ASSERT_TRUE(rev.has_value());
        EXPECT_EQ(sam.edge(*rev).behaviour, sam.behaviours().reverse(sam.edge(e).behaviour));
    }
}

TEST(GroundTruth, AssignBehavioursOfACross) {
    // Arms east, north, west, south; from the west arm (heading east): north is left.
    const std::vector<sam::synth::Vec2> arms{{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
    const auto b = sam::synth::assign_behaviours(arms, 2);
    EXPECT_EQ(b[0], 1);
    EXPECT_EQ(b[1], 0);
    EXPECT_EQ(b[3], 2);
    EXPECT_EQ(b[2], -1);
}

TEST(GroundTruth, HeadingSlotRule) {
    EXPECT_EQ(sam::synth::heading_slot({1, 0}), 0);    // east
    EXPECT_EQ(sam::synth::heading_slot({-1, 0}), 1);   // west
    EXPECT_EQ(sam::synth::heading_slot({0, 1}), 0);    // south (image y down)
    EXPECT_EQ(sam::synth::heading_slot({0, -1}), 1);   // north
}

// Arm changepoints sit about node_k corridor widths from their junction in the rendering,
// as in the reference annotations.
TEST(GroundTruth, ArmNodesNearJunctions) {
    const auto m = sam::synth::generate_map(MapType::floorplan, 3);
    const auto& r = m.rendering;
    const double s = r.transform.scale();
    const auto edges = r.gt.sam.edges();
    for (std::size_t i = 0; i < edges.size(); ++i) {
        const auto& via = r.gt.via[i];
        if (std::isnan(via.x())) continue;
        const auto& n = r.gt.sam.node(r.gt.sam.source(edges[i]));
        const double d = std::hypot(n.x - via.x(), n.y - via.y()) / s;  // metres
        EXPECT_GT(d, 0.5);
        EXPECT_LT(d, 4.0 + 1.0);
    }
}

}  // namespace
