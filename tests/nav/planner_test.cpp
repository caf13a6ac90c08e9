// The planner: executable routes (next behaviour in the arrival slot), weights, unreachable
// goals, and every pair of nodes of every reference annotation.
#include <filesystem>
#include <map>

#include <gtest/gtest.h>

#include "junction.hpp"

#include "sam/error.hpp"
#include "sam/io/reference_json.hpp"
#include "sam/nav/crop.hpp"
#include "sam/nav/planner.hpp"
#include "sam_test_paths.hpp"

namespace {

using sam::NodeKind;
using sam::Sam;
namespace nav = sam::nav;

using sam::test::L;
using sam::test::F;
using sam::test::R;

using sam::test::Junction;

std::string behaviours(const Sam& sam, const nav::Plan& plan) {
    std::string out;
    for (auto e : plan.edges) out += sam.behaviours().name(sam.edge(e).behaviour) + " ";
    return out;
}

TEST(Planner, RoutesUseTheArrivalSlot) {
    Junction j;
    const auto& sam = j.sam;
    // Arriving at e from E heads west (slot 1): s is a left turn from there.
    auto plan = nav::plan_from_node(sam, j.n["E"], j.n["S"]);
    ASSERT_TRUE(plan);
    EXPECT_EQ(behaviours(sam, *plan), "go-forward turn-left go-forward ");
    EXPECT_EQ(nav::check_plan(sam, *plan), "");
    EXPECT_EQ(nav::arrival_slot(sam, plan->edges[0]), 1);
}

TEST(Planner, NoUTurnAtAChangepoint) {
    // On edge w -> e (heading east) the robot cannot turn back to W at e: the only way is on to
    // E, turn round in that room and come back, which a route may do only when allowed to pass
    // through destinations.
    Junction j;
    const auto& sam = j.sam;
    auto we = *sam.find_edge(j.n["w"], j.n["e"]);
    EXPECT_FALSE(nav::plan_from_edge(sam, we, j.n["W"]));
    nav::PlanOptions through;
    through.through_destinations = true;
    auto plan = nav::plan_from_edge(sam, we, j.n["W"], through);
    ASSERT_TRUE(plan);
    EXPECT_EQ(plan->edges.size(), 5u);
    EXPECT_EQ(sam.node(sam.target(plan->edges[1])).id, "E");
    EXPECT_EQ(nav::check_plan(sam, *plan), "");
}

TEST(Planner, StartEdgeIntoAGoal) {
    Junction j;
    auto ws = *j.sam.find_edge(j.n["w"], j.n["s"]);
    auto plan = nav::plan_from_edge(j.sam, ws, j.n["s"]);
    ASSERT_TRUE(plan);
    ASSERT_EQ(plan->edges.size(), 1u);
    EXPECT_TRUE(plan->edges[0] == ws);
    EXPECT_TRUE(nav::plan_from_node(j.sam, j.n["s"], j.n["s"])->edges.empty());
}

TEST(Planner, UnreachableGoal) {
    Junction j;
    const auto lone = j.sam.add_node(NodeKind::destination, 500, 500, "lone");
    EXPECT_FALSE(nav::plan_from_node(j.sam, j.n["W"], lone));
}

TEST(Planner, WeightsPickDifferentRoutes) {
    // Two ways from A to B: one hop of length 1000, or three hops of 10 each.
    Sam sam;
    auto a = sam.add_node(NodeKind::destination, 0, 0, "A");
    auto m1 = sam.add_node(NodeKind::changepoint, 10, 0, "m1");
    auto m2 = sam.add_node(NodeKind::changepoint, 20, 0, "m2");
    auto b = sam.add_node(NodeKind::destination, 30, 0, "B");
    auto far = sam.add_node(NodeKind::changepoint, 15, 1000, "far");
    sam.add_edge(a, m1, F, 0);
    sam.add_edge(m1, m2, F, 0);
    sam.add_edge(m2, b, F, 0);
    sam.add_edge(a, far, F, 0);
    sam.add_edge(far, b, F, 0);
    // Reverse edges (slot 1, heading back west) say how the robot arrives at each node.
    sam.add_edge(m1, a, F, 1);
    sam.add_edge(m2, m1, F, 1);
    sam.add_edge(b, m2, F, 1);
    sam.add_edge(far, a, F, 1);
    sam.add_edge(b, far, F, 1);
    auto by_length = nav::plan_from_node(sam, a, b, {nav::Weight::length, false});
    auto by_hops = nav::plan_from_node(sam, a, b, {nav::Weight::hops, false});
    ASSERT_TRUE(by_length && by_hops);
    EXPECT_EQ(by_length->edges.size(), 3u);
    EXPECT_EQ(by_hops->edges.size(), 2u);
    EXPECT_DOUBLE_EQ(by_hops->cost, 2.0);
    EXPECT_THROW(nav::parse_weight("metres"), sam::UsageError);
}

TEST(Planner, CheckPlanFindsAWrongSlot) {
    Junction j;
    const auto& sam = j.sam;
    nav::Plan bad;
    bad.edges = {*sam.find_edge(j.n["E"], j.n["e"]), *sam.find_edge(j.n["e"], j.n["E"])};
    // Arriving at e heading west, the edge back east (slot 0) is a U-turn.
    EXPECT_NE(nav::check_plan(sam, bad), "");
    bad.edges = {*sam.find_edge(j.n["E"], j.n["e"]), *sam.find_edge(j.n["s"], j.n["w"])};
    EXPECT_NE(nav::check_plan(sam, bad).find("do not join"), std::string::npos);
}

TEST(Crop, HopsAroundTheEdge) {
    Junction j;
    const auto& sam = j.sam;
    auto Ee = *sam.find_edge(j.n["E"], j.n["e"]);
    nav::CropOptions one;
    one.successor_hops = 1;
    one.predecessor_hops = 0;
    const auto crop = nav::make_crop(sam, Ee, one);
    // Nodes: E, e and e's successors (E, w, s).
    EXPECT_EQ(crop.num_nodes(), 4u);
    ASSERT_GE(crop.centre, 0);
    EXPECT_TRUE(crop.edges[static_cast<std::size_t>(crop.centre)] == Ee);
    for (std::size_t i = 0; i < crop.num_edges(); ++i) {
        EXPECT_LT(crop.edge_src[i], static_cast<int>(crop.num_nodes()));
        EXPECT_EQ(crop.edge_behaviour[i], sam.edge(crop.edges[i]).behaviour);
    }
    const auto full = nav::make_crop(sam, Ee);
    EXPECT_EQ(full.num_edges(), sam.num_edges());
    nav::CropOptions small;
    small.max_edges = 3;
    const auto cut = nav::make_crop(sam, Ee, small);
    EXPECT_EQ(cut.num_edges(), 3u);
    EXPECT_GE(cut.centre, 0);
}

// Every ordered pair of nodes of every reference annotation: where a route exists it uses only
// existing edges, behaviours of the set and the arrival slot at every node; most pairs have one.
TEST(Planner, EveryReferencePairGivesAnExecutableRoute) {
    const std::filesystem::path ref = sam::test::reference_dir;
    if (!std::filesystem::is_directory(ref)) GTEST_SKIP() << "reference maps not found at " << ref;
    int maps = 0;
    for (const char* dir : {"hand_drawn", "satmap"}) {
        if (!std::filesystem::is_directory(ref / dir)) continue;
        std::vector<std::filesystem::path> files;
        for (const auto& f : std::filesystem::directory_iterator(ref / dir))
            if (f.path().string().ends_with("_graph.json")) files.push_back(f.path());
        std::sort(files.begin(), files.end());
        for (const auto& f : files) {
            sam::io::ReferenceImportOptions opt;
            opt.image_height = 1000;  // the flip only mirrors y: slots and topology do not care
            const Sam sam = sam::io::read_reference_json(f.string(), opt);
            std::size_t pairs = 0, routed = 0;
            for (auto a : sam.nodes()) {
                for (auto b : sam.nodes()) {
                    if (a == b) continue;
                    ++pairs;
                    auto plan = nav::plan_from_node(sam, a, b);
                    if (!plan) continue;
                    ++routed;
                    ASSERT_EQ(nav::check_plan(sam, *plan), "") << f << " " << sam.node(a).id << " -> " << sam.node(b).id;
                    ASSERT_FALSE(plan->edges.empty());
                    EXPECT_TRUE(sam.source(plan->edges.front()) == a);
                    EXPECT_TRUE(sam.target(plan->edges.back()) == b);
                }
            }
            // Annotation slips (a slot the wrong way round) cut off a few pairs, never most.
            EXPECT_GT(static_cast<double>(routed), 0.5 * static_cast<double>(pairs)) << f;
            ++maps;
        }
    }
    EXPECT_GT(maps, 0);
}

}  // namespace
