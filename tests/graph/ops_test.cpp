#include "sam/graph/ops.hpp"

#include <gtest/gtest.h>

#include "sam/graph/validate.hpp"

namespace sam {
namespace {

TEST(OpsTest, MakeBidirectionalAddsReversedBehaviourInTheRightSlot) {
    // Corridor a - b heading east, then b turns left (north, up in the image) to c.
    Sam sam;
    const auto a = sam.add_node(NodeKind::changepoint, 0, 50);
    const auto b = sam.add_node(NodeKind::changepoint, 50, 50);
    const auto c = sam.add_node(NodeKind::changepoint, 50, 0);
    const auto d = sam.add_node(NodeKind::changepoint, 100, 50);
    sam.add_edge(a, b, 1, 0);
    sam.add_edge(b, d, 1, 0);   // b's slot 0 heads east
    sam.add_edge(b, c, 0, 0);   // left, north
    sam.add_edge(c, b, 2, 1);   // c -> b exists already: only b -> a and d -> b are missing
    EXPECT_EQ(make_bidirectional(sam), 2u);
    const auto ba = sam.find_edge(b, a);
    ASSERT_TRUE(ba);
    EXPECT_EQ(sam.edge(*ba).behaviour, 1);
    EXPECT_EQ(sam.edge(*ba).slot, 1);  // west = opposite of slot 0's go-forward
    const auto db = sam.find_edge(d, b);
    ASSERT_TRUE(db);
    EXPECT_EQ(sam.edge(*db).behaviour, 1);
    EXPECT_EQ(make_bidirectional(sam), 0u);
    ValidationOptions opt;
    const auto r = validate(sam, opt);
    for (const auto& i : r.issues) EXPECT_NE(i.code, "missing-reverse") << i.message;
    // Ids stay unique.
    std::set<std::string> ids;
    for (auto e : sam.edges()) EXPECT_TRUE(ids.insert(sam.edge(e).id).second);
}

TEST(Pieces, CountsWeakComponentsTheLargestAndLoneDestinations) {
    Sam s(BehaviourSet::decision());
    EXPECT_EQ(pieces(s).count, 0u);
    const auto a = s.add_node(NodeKind::changepoint, 0, 0, "a");
    const auto b = s.add_node(NodeKind::changepoint, 10, 0, "b");
    const auto c = s.add_node(NodeKind::destination, 20, 0, "c");
    const auto d = s.add_node(NodeKind::changepoint, 50, 0, "d");
    const auto e = s.add_node(NodeKind::destination, 60, 0, "e");
    s.add_node(NodeKind::destination, 90, 0, "lone");
    s.add_edge(a, b, 1, 0);
    s.add_edge(c, b, 1, 0);  // one direction is enough to join (weakly connected)
    s.add_edge(e, d, 1, 0);
    const auto p = pieces(s);
    EXPECT_EQ(p.count, 3u);  // {a, b, c}, {d, e}, {lone}
    EXPECT_EQ(p.largest, 3u);
    EXPECT_EQ(p.lone_destinations, 1u);
    s.add_edge(b, d, 1, 1);
    EXPECT_EQ(pieces(s).count, 2u);
    EXPECT_EQ(pieces(s).largest, 5u);
}

}  // namespace
}  // namespace sam
