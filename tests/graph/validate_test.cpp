#include "sam/graph/validate.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace sam {
namespace {

// A T-junction-like SAM: a -> b go-forward both ways, b -> c turn-left / c -> b turn-right, d destination.
Sam make_valid() {
    Sam sam;
    sam.props().image_width = 100;
    sam.props().image_height = 100;
    const auto a = sam.add_node(NodeKind::changepoint, 10, 50);
    const auto b = sam.add_node(NodeKind::changepoint, 50, 50);
    const auto c = sam.add_node(NodeKind::changepoint, 50, 10);
    const auto d = sam.add_node(NodeKind::destination, 90, 50);
    sam.add_edge(a, b, 1, 0);
    sam.add_edge(b, a, 1, 1);
    sam.add_edge(b, c, 0, 0);
    sam.add_edge(c, b, 2, 0);
    sam.add_edge(b, d, 1, 0);
    sam.add_edge(d, b, 1, 0);
    return sam;
}

std::size_t count_code(const ValidationReport& r, const std::string& code) {
    std::size_t n = 0;
    for (const auto& i : r.issues) n += i.code == code;
    return n;
}

TEST(ValidateTest, ValidGraphPasses) {
    const auto r = validate(make_valid());
    EXPECT_TRUE(r.valid()) << r.to_text();
    EXPECT_EQ(r.issues.size(), 0u) << r.to_text();
}

TEST(ValidateTest, DuplicateBehaviourInSlot) {
    Sam sam = make_valid();
    const auto e = sam.add_node(NodeKind::changepoint, 50, 90);
    sam.add_edge(1, e, 0, 0);  // second turn-left in slot 0 of b
    sam.add_edge(e, 1, 2, 0);
    const auto r = validate(sam);
    EXPECT_FALSE(r.valid());
    EXPECT_EQ(count_code(r, "duplicate-behaviour"), 1u) << r.to_text();
}

TEST(ValidateTest, SameBehaviourInOtherSlotIsFine) {
    Sam sam = make_valid();
    const auto e = sam.add_node(NodeKind::changepoint, 50, 90);
    sam.add_edge(1, e, 0, 1);
    sam.add_edge(e, 1, 2, 0);
    EXPECT_TRUE(validate(sam).valid()) << validate(sam).to_text();
}

TEST(ValidateTest, MissingAndInconsistentReverse) {
    Sam sam = make_valid();
    boost::remove_edge(2, 1, sam.graph());  // c -> b gone
    auto r = validate(sam);
    EXPECT_EQ(count_code(r, "missing-reverse"), 1u) << r.to_text();
    EXPECT_FALSE(r.valid());

    Sam sam2 = make_valid();
    sam2.edge(*sam2.find_edge(2, 1)).behaviour = 0;  // reverse of turn-left is turn-left: wrong
    r = validate(sam2);
    EXPECT_EQ(count_code(r, "inconsistent-reverse"), 2u) << r.to_text();
    EXPECT_TRUE(r.valid());  // a warning by default
    ValidationOptions strict;
    strict.inconsistent_reverse_is_error = true;
    EXPECT_FALSE(validate(sam2, strict).valid());
}

TEST(ValidateTest, DestinationOutDegree) {
    Sam sam = make_valid();
    const auto e = sam.add_node(NodeKind::changepoint, 95, 90);
    sam.add_edge(3, e, 0, 0);
    sam.add_edge(e, 3, 2, 0);
    const auto r = validate(sam);
    EXPECT_EQ(count_code(r, "destination-out-degree"), 1u) << r.to_text();
}

TEST(ValidateTest, DuplicateIdsNonFiniteAndOutside) {
    Sam sam = make_valid();
    sam.node(2).id = "n0";
    sam.node(1).x = std::nan("");
    sam.node(3).y = 150;
    sam.edge(*sam.find_edge(0, 1)).id = "e1";
    const auto r = validate(sam);
    EXPECT_EQ(count_code(r, "duplicate-id"), 2u) << r.to_text();
    EXPECT_EQ(count_code(r, "non-finite-position"), 1u) << r.to_text();
    EXPECT_EQ(count_code(r, "outside-image"), 1u) << r.to_text();
}

TEST(ValidateTest, UnknownBehaviourSelfLoopParallelEdge) {
    Sam sam = make_valid();
    sam.edge(*sam.find_edge(0, 1)).behaviour = 7;
    sam.add_edge(0, 0, 1, 1);
    sam.add_edge(3, 1, 0, 1);  // parallel to d -> b
    const auto r = validate(sam);
    EXPECT_EQ(count_code(r, "unknown-behaviour"), 1u) << r.to_text();
    EXPECT_EQ(count_code(r, "self-loop"), 1u) << r.to_text();
    EXPECT_EQ(count_code(r, "duplicate-edge"), 1u) << r.to_text();
}

TEST(ValidateTest, EmptyGraphIsAnError) {
    const auto r = validate(Sam{});
    EXPECT_FALSE(r.valid());
    EXPECT_EQ(count_code(r, "empty-graph"), 1u);
    EXPECT_NE(r.to_text().find("INVALID: 1 error(s)"), std::string::npos) << r.to_text();
}

}  // namespace
}  // namespace sam
