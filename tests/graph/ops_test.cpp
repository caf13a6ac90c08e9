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

}  // namespace
}  // namespace sam
