#include <gtest/gtest.h>
#include <torch/torch.h>

#include "sam/edges/assemble.hpp"
#include "sam/edges/sinkhorn.hpp"
#include "sam/graph/validate.hpp"

using namespace sam;
using namespace sam::edges;

namespace {
// A corridor along x: nodes 0 (0,0), 1 (50,0), 2 (150,0); node 3 north of node 1 (50,-50).
std::vector<NodePoint> corridor() { return {{0, 0, false}, {50, 0, false}, {150, 0, false}, {50, -50, false}}; }
Sam sam_of(const std::vector<NodePoint>& nodes) {
    Sam s;
    for (const auto& n : nodes) s.add_node(n.destination ? NodeKind::destination : NodeKind::changepoint, n.x, n.y);
    return s;
}
CandidateEdge cand(const std::vector<NodePoint>& nodes, int src, int dst, int b, int slot, double score, double scale) {
    CandidateEdge e{src, dst, b, slot, score, scale, 0.0};
    e.length = std::hypot(nodes[dst].x - nodes[src].x, nodes[dst].y - nodes[src].y);
    return e;
}
}  // namespace

TEST(Assemble, DecodeThresholdsTheAssignment) {
    auto nodes = corridor();
    std::vector<Neighbour> nb = {{1, 0, 0, false}, {3, 0, 0, false}};
    auto a = torch::zeros({3, 7});
    a[0][class_of(1, 0, 3)] = 0.9;  // node 1 go-forward in slot 0
    a[1][class_of(0, 1, 3)] = 0.4;  // below threshold
    auto e = decode_assignment(a, nb, nodes, 0, 3, 0.5, 200);
    ASSERT_EQ(e.size(), 1u);
    EXPECT_EQ(e[0].dst, 1);
    EXPECT_EQ(e[0].behaviour, 1);
    EXPECT_EQ(e[0].slot, 0);
    EXPECT_NEAR(e[0].length, 50, 1e-9);
    EXPECT_EQ(e[0].scale, 200);
}

TEST(Assemble, ImpliedHeadings) {
    auto nodes = corridor();
    const auto set = BehaviourSet::decision();
    // 1 -> 3 points north (up on screen). As a left turn the robot heads east.
    auto h = implied_heading(set, cand(nodes, 1, 3, 0, 0, 1, 1), nodes);
    EXPECT_NEAR(h.x, 1, 1e-9);
    EXPECT_NEAR(h.y, 0, 1e-9);
    auto r = implied_heading(set, cand(nodes, 1, 3, 2, 0, 1, 1), nodes);
    EXPECT_NEAR(r.x, -1, 1e-9);
    auto f = implied_heading(set, cand(nodes, 1, 3, 1, 0, 1, 1), nodes);
    EXPECT_NEAR(f.y, -1, 1e-9);
}

TEST(Assemble, MergePrefersShorterEdges) {
    auto nodes = corridor();
    const auto set = BehaviourSet::decision();
    // Small scale: 0 -> 1 go-forward. Large scale: 0 -> 2 go-forward (same slot, longer), and
    // 2 -> 1 which the small scale did not reach.
    std::vector<std::vector<CandidateEdge>> scales = {
        {cand(nodes, 0, 1, 1, 0, 0.9, 100)},
        {cand(nodes, 0, 2, 1, 0, 0.95, 400), cand(nodes, 2, 1, 1, 0, 0.8, 400)}};
    MergeStats st;
    auto m = merge_scales(scales, nodes, set, &st);
    ASSERT_EQ(m.size(), 2u);
    EXPECT_EQ(m[0].src, 0);
    EXPECT_EQ(m[0].dst, 1);
    EXPECT_EQ(m[1].src, 2);
    EXPECT_EQ(st.candidates, (std::vector<std::size_t>{1, 2}));
    EXPECT_EQ(st.kept, (std::vector<std::size_t>{1, 1}));
}

TEST(Assemble, MergeAlignsHeadingSlotsAcrossScales) {
    auto nodes = corridor();
    const auto set = BehaviourSet::decision();
    // Small scale at node 1: the left turn to 3 (north) says slot 0 heads east. The large
    // scale labels east slot 1 (go-forward 1 -> 2) and west slot 0 (go-forward 1 -> 0): its
    // labels must be swapped, putting 1 -> 2 in slot 0 and 1 -> 0 in slot 1.
    std::vector<std::vector<CandidateEdge>> scales = {
        {cand(nodes, 1, 3, 0, 0, 0.9, 100)},
        {cand(nodes, 1, 2, 1, 1, 0.9, 400), cand(nodes, 1, 0, 1, 0, 0.9, 400)}};
    MergeStats st;
    auto m = merge_scales(scales, nodes, set, &st);
    EXPECT_EQ(st.slot_swaps, 1u);
    ASSERT_EQ(m.size(), 3u);
    for (const auto& e : m) {
        if (e.dst == 2) {
            EXPECT_EQ(e.slot, 0);
        }
        if (e.dst == 0) {
            EXPECT_EQ(e.slot, 1);
        }
    }
}

TEST(Assemble, ConstraintKeepsHighestScore) {
    auto nodes = corridor();
    auto s = sam_of(nodes);
    auto v = s.nodes();
    EdgeProps a;
    a.behaviour = 1;
    a.slot = 0;
    a.score = 0.6;
    s.add_edge(v[1], v[2], a);
    a.score = 0.9;
    s.add_edge(v[1], v[0], a);  // same slot and behaviour: conflict
    a.behaviour = 0;
    s.add_edge(v[1], v[3], a);
    EXPECT_EQ(enforce_structural_constraint(s), 1u);
    ASSERT_EQ(s.num_edges(), 2u);
    EXPECT_TRUE(s.find_edge(v[1], v[0]).has_value());
    EXPECT_FALSE(s.find_edge(v[1], v[2]).has_value());
    EXPECT_TRUE(s.find_edge(v[1], v[3]).has_value());
}

TEST(Assemble, BidirectionalAndValid) {
    auto nodes = corridor();
    auto s = sam_of(nodes);
    std::vector<CandidateEdge> e = {cand(nodes, 0, 1, 1, 0, 0.9, 100), cand(nodes, 1, 2, 1, 0, 0.9, 100),
                                    cand(nodes, 1, 3, 0, 0, 0.8, 100)};
    auto st = assemble(s, e);
    EXPECT_EQ(st.predicted, 3u);
    EXPECT_EQ(st.reverse_added, 3u);
    EXPECT_EQ(st.removed, 0u);
    auto v = s.nodes();
    auto back = s.find_edge(v[3], v[1]);
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(s.edge(*back).behaviour, 2);  // reverse of turn-left
    EXPECT_EQ(*s.edge(*back).scale, 100);
    for (auto x : s.nodes()) {
        std::map<std::pair<int, int>, int> n;
        for (auto oe : boost::make_iterator_range(boost::out_edges(x, s.graph()))) {
            const auto key = std::make_pair(s.edge(oe).slot, s.edge(oe).behaviour);
            EXPECT_EQ(++n[key], 1);
        }
    }
}

namespace sam::edges {
namespace {

CandidateEdge cand(int s, int d, int b, int slot, double score) {
    CandidateEdge c;
    c.src = s;
    c.dst = d;
    c.behaviour = b;
    c.slot = slot;
    c.score = score;
    return c;
}

// Destinations keep one exit with a consistent pair; the structural constraint holds; with
// drop_unpaired_edges(drop=true) the whole output validates.
TEST(AssembleValidTest, DestinationsAndConstraintAfterConflicts) {
    Sam sam;
    sam.add_node(NodeKind::changepoint, 0, 50);     // 0
    sam.add_node(NodeKind::changepoint, 50, 50);    // 1
    sam.add_node(NodeKind::changepoint, 100, 50);   // 2
    sam.add_node(NodeKind::destination, -50, 50);   // 3, at the corridor's west end
    sam.add_node(NodeKind::changepoint, -50, 100);  // 4
    const std::vector<CandidateEdge> edges = {
        cand(0, 1, 1, 0, 0.9), cand(1, 2, 1, 0, 0.9),
        cand(0, 2, 1, 0, 0.4),                         // same slot and behaviour as 0 -> 1 at node 0
        cand(3, 0, 1, 0, 0.8), cand(3, 4, 1, 0, 0.3),  // a destination with two exits
    };
    const auto st = assemble(sam, edges);
    for (const auto& i : validate(sam).issues) {
        EXPECT_NE(i.code, "destination-out-degree") << i.where;
        EXPECT_NE(i.code, "duplicate-behaviour") << i.where;
    }
    EXPECT_FALSE(sam.find_edge(0, 2));
    drop_unpaired_edges(sam, true);
    const auto report = validate(sam);
    EXPECT_TRUE(report.valid()) << report.to_text();
    EXPECT_FALSE(sam.find_edge(2, 0));
    EXPECT_TRUE(sam.find_edge(3, 0));
    EXPECT_FALSE(sam.find_edge(3, 4));
    EXPECT_FALSE(sam.find_edge(4, 3));
    EXPECT_GE(st.removed, 2u);
}

}  // namespace
}  // namespace sam::edges
