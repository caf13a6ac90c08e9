// Tasks (A), (B), (C) with exact expected counts, in both edge modes.
#include <filesystem>

#include <gtest/gtest.h>

#include "sam/eval/evaluate.hpp"
#include "sam/io/image.hpp"
#include "sam/io/reference_json.hpp"
#include "sam_fixture.hpp"
#include "sam_test_paths.hpp"

namespace sam::eval {
namespace {

using test::lattice_changepoints;
using test::lattice_edges;
using test::lattice_sam;

const Counts& A(const MapEvaluation& e) { return e.counts.nodes; }
const Counts& B(const MapEvaluation& e) { return e.counts.edges; }
const Counts& C(const MapEvaluation& e) { return e.counts.behaviours; }

EvalOptions mode(EdgeMode m) {
    EvalOptions o;
    o.edge_mode = m;
    return o;
}

class BothModes : public ::testing::TestWithParam<EdgeMode> {};

TEST_P(BothModes, IdenticalGraphsScoreOne) {
    const Sam gt = lattice_sam();
    const auto e = evaluate(gt, gt, mode(GetParam()));
    EXPECT_EQ(A(e), (Counts{lattice_changepoints, lattice_changepoints, lattice_changepoints}));
    EXPECT_EQ(B(e), (Counts{lattice_edges, lattice_edges, lattice_edges}));
    EXPECT_EQ(C(e), (Counts{lattice_edges, lattice_edges, lattice_edges}));
    EXPECT_EQ(e.counts.destinations, (Counts{2, 2, 2}));
    for (const auto* c : {&A(e), &B(e), &C(e)}) {
        EXPECT_EQ(c->precision(), 1.0);
        EXPECT_EQ(c->recall(), 1.0);
        EXPECT_EQ(c->f1(), 1.0);
    }
    EXPECT_EQ(e.radius, 20.0);
    EXPECT_TRUE(e.notes.empty());
    for (const auto& d : e.diff.pred_nodes) EXPECT_EQ(d.status, DiffStatus::matched);
    for (const auto& d : e.diff.gt_edges) EXPECT_EQ(d.status, DiffStatus::matched);
}

TEST_P(BothModes, DeletingKChangepoints) {
    const Sam gt = lattice_sam();
    for (std::size_t k : {1u, 2u, 5u}) {
        // Delete changepoints 0..k-1 and every edge at them.
        std::size_t lost_edges = 0;
        for (NodeId v = 0; v < k; ++v) lost_edges += test::degree(gt, v);
        // Edges between two deleted nodes were counted twice.
        for (auto e : gt.edges())
            if (gt.source(e) < k && gt.target(e) < k) --lost_edges;
        const Sam pred = filter_nodes(gt, [&](NodeId v) { return v >= k; });
        const auto e = evaluate(pred, gt, mode(GetParam()));
        EXPECT_EQ(A(e), (Counts{lattice_changepoints - k, lattice_changepoints - k, lattice_changepoints}));
        const std::size_t left = lattice_edges - lost_edges;
        EXPECT_EQ(B(e), (Counts{left, left, lattice_edges}));
        EXPECT_EQ(C(e), (Counts{left, left, lattice_edges}));
        EXPECT_EQ(A(e).precision(), 1.0);
        EXPECT_DOUBLE_EQ(A(e).recall(), double(lattice_changepoints - k) / lattice_changepoints);
    }
}

TEST_P(BothModes, MovingOneWithinTheRadiusChangesNothing) {
    const Sam gt = lattice_sam();
    Sam pred = gt;
    pred.node(5).x += 12;
    pred.node(5).y += 15;  // 19.2 px < 20
    const auto e = evaluate(pred, gt, mode(GetParam()));
    EXPECT_EQ(A(e).tp, lattice_changepoints);
    EXPECT_EQ(B(e).tp, lattice_edges);
}

TEST(Evaluate, MovingOneBeyondTheRadius) {
    const Sam gt = lattice_sam();
    Sam pred = gt;
    pred.node(5).x += 21;  // node 5 = (1, 1): degree 8
    const std::size_t deg = test::degree(gt, 5);
    ASSERT_EQ(deg, 8u);

    const auto e2e = evaluate(pred, gt, mode(EdgeMode::end_to_end));
    EXPECT_EQ(A(e2e), (Counts{lattice_changepoints - 1, lattice_changepoints, lattice_changepoints}));
    // Its edges lose their partner: spurious on the predicted side, missed on the annotated side.
    EXPECT_EQ(B(e2e), (Counts{lattice_edges - deg, lattice_edges, lattice_edges}));
    EXPECT_EQ(C(e2e), (Counts{lattice_edges - deg, lattice_edges, lattice_edges}));
    EXPECT_EQ(e2e.diff.pred_nodes[5].status, DiffStatus::spurious);
    EXPECT_EQ(e2e.diff.gt_nodes[5].status, DiffStatus::missed);

    // In the paper's protocol edges go by node identity: the position does not matter.
    const auto paper = evaluate(pred, gt, mode(EdgeMode::paper));
    EXPECT_EQ(A(paper), A(e2e));
    EXPECT_EQ(B(paper), (Counts{lattice_edges, lattice_edges, lattice_edges}));

    // A larger radius takes it back.
    EvalOptions wide;
    wide.radius = 25.0;
    EXPECT_EQ(evaluate(pred, gt, wide).counts.nodes.tp, lattice_changepoints);
}

TEST_P(BothModes, FlippingOneBehaviour) {
    const Sam gt = lattice_sam();
    Sam pred = gt;
    const EdgeId e0 = pred.edges()[3];
    pred.edge(e0).behaviour = pred.edge(e0).behaviour == 0 ? 2 : 0;
    const auto e = evaluate(pred, gt, mode(GetParam()));
    EXPECT_EQ(A(e).tp, lattice_changepoints);
    EXPECT_EQ(B(e), (Counts{lattice_edges, lattice_edges, lattice_edges}));
    EXPECT_EQ(C(e), (Counts{lattice_edges - 1, lattice_edges, lattice_edges}));
    EXPECT_EQ(e.diff.pred_edges[3].status, DiffStatus::wrong_behaviour);
    EXPECT_EQ(e.diff.gt_edges[3].status, DiffStatus::wrong_behaviour);
    ASSERT_TRUE(e.diff.pred_edges[3].other);
}

TEST_P(BothModes, DroppingOneEdge) {
    const Sam gt = lattice_sam();
    Sam pred = gt;
    const EdgeId drop = pred.edges()[7];
    boost::remove_edge(drop, pred.graph());
    const auto e = evaluate(pred, gt, mode(GetParam()));
    EXPECT_EQ(B(e), (Counts{lattice_edges - 1, lattice_edges - 1, lattice_edges}));
    EXPECT_EQ(C(e), (Counts{lattice_edges - 1, lattice_edges - 1, lattice_edges}));
    EXPECT_EQ(B(e).precision(), 1.0);
    std::size_t missed = 0;
    for (const auto& d : e.diff.gt_edges) missed += d.status == DiffStatus::missed;
    EXPECT_EQ(missed, 1u);
}

TEST_P(BothModes, AddingOneSpuriousEdge) {
    const Sam gt = lattice_sam();
    Sam pred = gt;
    pred.add_edge(0, 11, 1, 0);
    const auto e = evaluate(pred, gt, mode(GetParam()));
    EXPECT_EQ(B(e), (Counts{lattice_edges, lattice_edges + 1, lattice_edges}));
    for (const auto& d : e.diff.pred_edges)
        EXPECT_EQ(d.status, pred.source(d.edge) == 0 && pred.target(d.edge) == 11 ? DiffStatus::spurious : DiffStatus::matched);
}

INSTANTIATE_TEST_SUITE_P(EdgeModes, BothModes, ::testing::Values(EdgeMode::paper, EdgeMode::end_to_end),
                         [](const auto& info) { return info.param == EdgeMode::paper ? "paper" : "end_to_end"; });

TEST(Evaluate, DestinationsAreMatchedSeparatelyAndNotScoredByA) {
    const Sam gt = lattice_sam();
    Sam pred = gt;
    pred.node(12).x += 30;  // destination d0 beyond the radius: its 2 edges drop out end to end
    const auto e = evaluate(pred, gt);
    EXPECT_EQ(A(e).tp, lattice_changepoints);
    EXPECT_EQ(e.counts.destinations, (Counts{1, 2, 2}));
    EXPECT_EQ(B(e).tp, lattice_edges - 2);
    // A changepoint never matches a destination, even at the same spot.
    Sam kinds = gt;
    kinds.node(0).kind = NodeKind::destination;
    const auto k = evaluate(kinds, gt);
    EXPECT_EQ(A(k), (Counts{lattice_changepoints - 1, lattice_changepoints - 1, lattice_changepoints}));
    EXPECT_EQ(k.counts.destinations, (Counts{2, 3, 2}));
}

TEST(Evaluate, SatelliteRadiusAndUnknownMapType) {
    const Sam gt = lattice_sam("satellite");
    Sam pred = gt;
    pred.node(0).x += 45;
    auto e = evaluate(pred, gt);
    EXPECT_EQ(e.radius, 50.0);
    EXPECT_EQ(A(e).tp, lattice_changepoints);
    Sam unknown = lattice_sam("");
    e = evaluate(unknown, unknown);
    EXPECT_EQ(e.radius, 20.0);
    ASSERT_EQ(e.notes.size(), 1u);
    EXPECT_NE(e.notes[0].find("map type unknown"), std::string::npos);
}

TEST(Evaluate, PaperModeNotesIdsNotInTheAnnotation) {
    const Sam gt = lattice_sam();
    Sam pred = gt;
    pred.node(3).id = "elsewhere";
    const auto e = evaluate(pred, gt, mode(EdgeMode::paper));
    ASSERT_FALSE(e.notes.empty());
    EXPECT_NE(e.notes[0].find("1 of 14"), std::string::npos) << e.notes[0];
    EXPECT_EQ(B(e).tp, lattice_edges - test::degree(gt, 3));
}

TEST(Evaluate, BehavioursComparedByName) {
    Sam gt = lattice_sam();
    // Same behaviours in another order: indices differ, names agree.
    Sam pred(BehaviourSet({"turn-right", "go-forward", "turn-left"}, {2, 1, 0}));
    pred.props().map_type = "sketch";
    for (auto v : gt.nodes()) pred.add_node(gt.node(v));
    for (auto e : gt.edges()) {
        EdgeProps p = gt.edge(e);
        p.behaviour = 2 - p.behaviour;
        pred.add_edge(gt.source(e), gt.target(e), p);
    }
    const auto e = evaluate(pred, gt);
    EXPECT_EQ(C(e).tp, lattice_edges);
    EXPECT_FALSE(e.notes.empty());
}

TEST(Evaluate, ParallelEdgesPairOneToOne) {
    Sam gt;
    gt.add_node(NodeKind::changepoint, 0, 0);
    gt.add_node(NodeKind::changepoint, 100, 0);
    gt.add_edge(0, 1, 1, 0);
    Sam pred = gt;
    pred.add_edge(0, 1, 0, 1);  // a second 0 -> 1 with another behaviour
    const auto e = evaluate(pred, gt);
    EXPECT_EQ(B(e), (Counts{1, 2, 1}));
    EXPECT_EQ(C(e), (Counts{1, 2, 1}));
    // The same-behaviour one is the partner, whatever the order.
    EXPECT_EQ(e.diff.pred_edges[0].status, DiffStatus::matched);
    EXPECT_EQ(e.diff.pred_edges[1].status, DiffStatus::spurious);
}

TEST(Counts, EmptyCasesAreDefinedAndFinite) {
    EXPECT_EQ((Counts{0, 0, 0}).precision(), 1.0);
    EXPECT_EQ((Counts{0, 0, 0}).recall(), 1.0);
    EXPECT_EQ((Counts{0, 0, 0}).f1(), 1.0);
    EXPECT_EQ((Counts{0, 0, 5}).precision(), 0.0);  // predicting nothing never passes a gate
    EXPECT_EQ((Counts{0, 0, 5}).recall(), 0.0);
    EXPECT_EQ((Counts{0, 3, 0}).precision(), 0.0);
    EXPECT_EQ((Counts{0, 3, 0}).recall(), 0.0);
    EXPECT_EQ((Counts{0, 3, 0}).f1(), 0.0);
    EXPECT_DOUBLE_EQ((Counts{2, 4, 8}).f1(), 2 * 0.5 * 0.25 / 0.75);

    const Sam empty;
    const auto e = evaluate(empty, empty);
    EXPECT_EQ(A(e).precision(), 1.0);
    const auto none = evaluate(empty, lattice_sam());
    EXPECT_EQ(A(none), (Counts{0, 0, lattice_changepoints}));
    EXPECT_EQ(B(none).recall(), 0.0);
}

TEST(Evaluate, MicroAverageSumsCounts) {
    TaskCounts t;
    t += evaluate(lattice_sam(), lattice_sam()).counts;
    Sam pred = lattice_sam();
    boost::remove_edge(pred.edges()[0], pred.graph());
    t += evaluate(pred, lattice_sam()).counts;
    EXPECT_EQ(t.edges, (Counts{2 * lattice_edges - 1, 2 * lattice_edges - 1, 2 * lattice_edges}));
}

// Every reference map scored against itself: 1.0 everywhere, in both modes.
TEST(Evaluate, ReferenceMapsAgainstThemselves) {
    const std::filesystem::path ref = test::reference_dir;
    if (!std::filesystem::is_directory(ref)) GTEST_SKIP() << "reference maps not found at " << ref;
    int maps = 0;
    for (const char* sub : {"hand_drawn", "satmap"}) {
        if (!std::filesystem::is_directory(ref / sub)) continue;
        for (const auto& f : std::filesystem::directory_iterator(ref / sub)) {
            const std::string name = f.path().filename().string();
            if (!name.ends_with("_graph.json")) continue;
            const std::string stem = name.substr(0, name.size() - 11);
            std::filesystem::path image = ref / sub / (stem + ".jpeg");
            if (!std::filesystem::exists(image)) image = ref / sub / (stem + ".png");
            io::ReferenceImportOptions opt;
            const auto size = io::image_size(image.string());
            opt.image_width = size.width;
            opt.image_height = size.height;
            opt.map_type = std::string(sub) == "satmap" ? "satellite" : "sketch";
            const Sam sam = io::read_reference_json(f.path().string(), opt);
            for (EdgeMode m : {EdgeMode::paper, EdgeMode::end_to_end}) {
                const auto e = evaluate(sam, sam, mode(m));
                const std::size_t cps = sam.count(NodeKind::changepoint);
                EXPECT_EQ(A(e), (Counts{cps, cps, cps})) << name;
                EXPECT_EQ(B(e), (Counts{sam.num_edges(), sam.num_edges(), sam.num_edges()})) << name << " " << to_string(m);
                EXPECT_EQ(C(e), B(e)) << name << " " << to_string(m);
            }
            ++maps;
        }
    }
    EXPECT_GE(maps, 1);
}

}  // namespace
}  // namespace sam::eval
