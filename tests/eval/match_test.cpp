// Node matching: radius, one-to-one, far pairs never block near ones.
#include <random>

#include <gtest/gtest.h>

#include "sam/eval/match.hpp"

namespace sam::eval {
namespace {

TEST(MatchPoints, DefaultRadiusPerMapType) {
    EXPECT_EQ(default_radius("satellite"), 50.0);
    EXPECT_EQ(default_radius("sketch"), 20.0);
    EXPECT_EQ(default_radius("floorplan"), 20.0);
    EXPECT_EQ(default_radius(""), 20.0);
}

TEST(MatchPoints, RadiusIsStrict) {
    const auto m = match_points({{0, 0}, {100, 0}}, {{19.999, 0}, {120, 0}}, 20.0);
    ASSERT_EQ(m.size(), 1u);
    EXPECT_EQ(m.a_to_b[0], 0);
    EXPECT_EQ(m.a_to_b[1], -1);
    EXPECT_EQ(m.b_to_a[1], -1);
}

TEST(MatchPoints, FarPairDoesNotBlockNearPair) {
    // Plain min-sum Hungarian on distances picks p0-g1 (30) + p1-g0 (21) = 51 over
    // p0-g0 (19) + p1-g1 (70) = 89, and then neither pair is within 20 px. The radius-aware
    // matching keeps the near pair.
    const auto m = match_points({{0, 0}, {40, 0}}, {{19, 0}, {-30, 0}}, 20.0);
    ASSERT_EQ(m.size(), 1u);
    EXPECT_EQ(m.a_to_b[0], 0);
    EXPECT_DOUBLE_EQ(m.total_distance, 19.0);
}

TEST(MatchPoints, MaximisesPairsThenMinimisesDistance) {
    // A chain a0 - b0 - a1 - b1: greedy nearest (a1-b0 at 5) leaves one pair; the best has two.
    const auto m = match_points({{0, 0}, {20, 0}}, {{15, 0}, {35, 0}}, 18.0);
    ASSERT_EQ(m.size(), 2u);
    EXPECT_EQ(m.a_to_b[0], 0);
    EXPECT_EQ(m.a_to_b[1], 1);
    EXPECT_DOUBLE_EQ(m.total_distance, 30.0);
    // Same count, less distance wins.
    const auto n = match_points({{0, 0}, {10, 0}}, {{1, 0}, {11, 0}}, 20.0);
    EXPECT_EQ(n.a_to_b[0], 0);
    EXPECT_EQ(n.a_to_b[1], 1);
    EXPECT_DOUBLE_EQ(n.total_distance, 2.0);
}

TEST(MatchPoints, OneToOne) {
    // Three predictions around one annotation: one pair.
    const auto m = match_points({{0, 0}, {1, 0}, {0, 1}}, {{0.5, 0.5}}, 20.0);
    EXPECT_EQ(m.size(), 1u);
    EXPECT_EQ(m.b_to_a[0] >= 0, true);
}

TEST(MatchPoints, EmptyAndBadInput) {
    EXPECT_EQ(match_points({}, {{1, 1}}, 20).size(), 0u);
    EXPECT_EQ(match_points({{1, 1}}, {}, 20).size(), 0u);
    EXPECT_THROW(match_points({{0, 0}}, {{0, 0}}, 0.0), std::invalid_argument);
    EXPECT_THROW(match_points({{0, 0}}, {{0, 0}}, -1.0), std::invalid_argument);
    EXPECT_THROW(match_points({{std::nan(""), 0}}, {{0, 0}}, 20.0), std::invalid_argument);
}

TEST(MatchPoints, ComponentsGiveTheSameCountAsOneBigProblem) {
    // Random clouds: the matched count equals the maximum bipartite matching size, checked
    // with a simple augmenting-path matcher on the "closer than radius" graph.
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0, 300);
    for (int rep = 0; rep < 20; ++rep) {
        std::vector<Point> a(40), b(35);
        for (auto& p : a) p = {u(rng), u(rng)};
        for (auto& p : b) p = {u(rng), u(rng)};
        const double r = 25;
        const auto m = match_points(a, b, r);
        std::vector<int> match_b(b.size(), -1);
        std::function<bool(std::size_t, std::vector<char>&)> augment = [&](std::size_t i, std::vector<char>& seen) {
            for (std::size_t j = 0; j < b.size(); ++j) {
                if (seen[j] || std::hypot(a[i].x - b[j].x, a[i].y - b[j].y) >= r) continue;
                seen[j] = 1;
                if (match_b[j] < 0 || augment(static_cast<std::size_t>(match_b[j]), seen)) {
                    match_b[j] = static_cast<int>(i);
                    return true;
                }
            }
            return false;
        };
        std::size_t best = 0;
        for (std::size_t i = 0; i < a.size(); ++i) {
            std::vector<char> seen(b.size(), 0);
            best += augment(i, seen);
        }
        EXPECT_EQ(m.size(), best) << "rep " << rep;
        for (const auto& [i, j] : m.pairs)
            EXPECT_LT(std::hypot(a[static_cast<std::size_t>(i)].x - b[static_cast<std::size_t>(j)].x,
                                 a[static_cast<std::size_t>(i)].y - b[static_cast<std::size_t>(j)].y), r);
    }
}

}  // namespace
}  // namespace sam::eval
