#include "sam/graph/sam.hpp"

#include <gtest/gtest.h>

namespace sam {
namespace {

TEST(BehaviourSetTest, DecisionSetReversesAndMirrors) {
    const auto set = BehaviourSet::decision();
    ASSERT_EQ(set.size(), 3u);
    EXPECT_EQ(set.name(0), "turn-left");
    EXPECT_EQ(set.reverse(0), 2);
    EXPECT_EQ(set.reverse(1), 1);
    EXPECT_EQ(set.mirrored(0), 2);
    EXPECT_EQ(set.mirrored(2), 0);
    EXPECT_EQ(set.mirrored(1), 1);
    EXPECT_EQ(set.index_of("go-forward"), 1);
    EXPECT_EQ(set.index_of("jump"), -1);
}

TEST(BehaviourSetTest, SpecRoundTripsAndSupportsOtherSets) {
    const auto set = BehaviourSet::from_spec("left:right,straight:straight,right:left,uturn:uturn");
    EXPECT_EQ(set.size(), 4u);
    EXPECT_EQ(set.reverse(3), 3);
    EXPECT_EQ(set.mirrored(0), 2);
    EXPECT_EQ(BehaviourSet::from_spec(set.to_spec()), set);
    EXPECT_EQ(BehaviourSet::from_spec(BehaviourSet::decision().to_spec()), BehaviourSet::decision());
}

TEST(BehaviourSetTest, RejectsBadSets) {
    EXPECT_THROW(BehaviourSet({"a", "b"}, {0}), std::invalid_argument);
    EXPECT_THROW(BehaviourSet({"a", "a"}, {0, 1}), std::invalid_argument);
    EXPECT_THROW(BehaviourSet({"a", "b", "c"}, {1, 2, 0}), std::invalid_argument);  // not an involution
    EXPECT_THROW(BehaviourSet::from_spec("a:b"), std::invalid_argument);
    EXPECT_THROW(BehaviourSet::from_spec("a"), std::invalid_argument);
}

TEST(SamTest, AddFindAndFilter) {
    Sam sam;
    const auto a = sam.add_node(NodeKind::changepoint, 1, 2);
    const auto b = sam.add_node(NodeKind::destination, 3, 4, "dest");
    sam.add_edge(a, b, 1, 0);
    sam.add_edge(b, a, 1, 0);
    EXPECT_EQ(sam.node(a).id, "n0");
    EXPECT_EQ(sam.find_node("dest"), b);
    EXPECT_FALSE(sam.find_node("nope"));
    EXPECT_TRUE(sam.find_edge(a, b));
    EXPECT_EQ(sam.count(NodeKind::destination), 1u);
    const Sam only_cp = filter_nodes(sam, [&](NodeId v) { return sam.node(v).kind == NodeKind::changepoint; });
    EXPECT_EQ(only_cp.num_nodes(), 1u);
    EXPECT_EQ(only_cp.num_edges(), 0u);
    Sam copy = sam;
    clear_edges(copy);
    EXPECT_EQ(copy.num_edges(), 0u);
    EXPECT_EQ(copy.num_nodes(), 2u);
}

}  // namespace
}  // namespace sam
