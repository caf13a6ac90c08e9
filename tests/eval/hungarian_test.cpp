// The assignment solver against brute force on small random matrices.
#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "sam/eval/hungarian.hpp"

namespace sam::eval {
namespace {

// Least total cost over every injective map of the smaller side into the larger.
double brute_force(const CostMatrix& c) {
    const bool rows_small = c.rows() <= c.cols();
    const std::size_t n = rows_small ? c.rows() : c.cols(), m = rows_small ? c.cols() : c.rows();
    std::vector<std::size_t> perm(m);
    std::iota(perm.begin(), perm.end(), 0);
    double best = std::numeric_limits<double>::infinity();
    // Every permutation of the larger side; its first n entries are the images.
    do {
        double s = 0;
        for (std::size_t i = 0; i < n; ++i) s += rows_small ? c.at(i, perm[i]) : c.at(perm[i], i);
        best = std::min(best, s);
    } while (std::next_permutation(perm.begin(), perm.end()));
    return best;
}

void expect_valid(const CostMatrix& c, const Assignment& a) {
    ASSERT_EQ(a.row_to_col.size(), c.rows());
    ASSERT_EQ(a.col_to_row.size(), c.cols());
    std::size_t assigned = 0;
    double total = 0;
    for (std::size_t i = 0; i < c.rows(); ++i) {
        const int j = a.row_to_col[i];
        if (j < 0) continue;
        ++assigned;
        ASSERT_LT(static_cast<std::size_t>(j), c.cols());
        EXPECT_EQ(a.col_to_row[static_cast<std::size_t>(j)], static_cast<int>(i));
        total += c.at(i, static_cast<std::size_t>(j));
    }
    EXPECT_EQ(assigned, std::min(c.rows(), c.cols()));
    EXPECT_DOUBLE_EQ(total, a.total_cost);
}

TEST(Hungarian, MatchesBruteForceOnRandomMatrices) {
    std::mt19937 rng(12345);
    std::uniform_real_distribution<double> real(0.0, 100.0);
    std::uniform_int_distribution<int> small(0, 4);  // many ties
    int checked = 0;
    for (std::size_t rows = 1; rows <= 6; ++rows)
        for (std::size_t cols = 1; cols <= 6; ++cols)
            for (int rep = 0; rep < 12; ++rep) {
                CostMatrix c(rows, cols);
                for (std::size_t i = 0; i < rows; ++i)
                    for (std::size_t j = 0; j < cols; ++j) c.at(i, j) = rep % 2 ? real(rng) : small(rng);
                const Assignment a = solve_assignment(c);
                expect_valid(c, a);
                EXPECT_NEAR(a.total_cost, brute_force(c), 1e-9) << rows << "x" << cols << " rep " << rep;
                ++checked;
            }
    EXPECT_EQ(checked, 6 * 6 * 12);
}

TEST(Hungarian, NegativeCostsAndKnownOptimum) {
    CostMatrix c(3, 3);
    const double v[3][3] = {{4, 1, 3}, {2, 0, 5}, {3, 2, 2}};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) c.at(static_cast<std::size_t>(i), static_cast<std::size_t>(j)) = v[i][j] - 10;
    const Assignment a = solve_assignment(c);
    EXPECT_EQ(a.row_to_col, (std::vector<int>{1, 0, 2}));
    EXPECT_DOUBLE_EQ(a.total_cost, 5 - 30);
}

TEST(Hungarian, EmptyAndDegenerate) {
    EXPECT_TRUE(solve_assignment(CostMatrix(0, 0)).row_to_col.empty());
    const Assignment a = solve_assignment(CostMatrix(0, 3));
    EXPECT_EQ(a.col_to_row, (std::vector<int>{-1, -1, -1}));
    const Assignment b = solve_assignment(CostMatrix(2, 0));
    EXPECT_EQ(b.row_to_col, (std::vector<int>{-1, -1}));
    CostMatrix bad(2, 2, 1.0);
    bad.at(1, 0) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(solve_assignment(bad), std::invalid_argument);
    bad.at(1, 0) = std::numeric_limits<double>::infinity();
    EXPECT_THROW(solve_assignment(bad), std::invalid_argument);
}

TEST(Hungarian, LargeMatrixIsAPermutationAndDeterministic) {
    // 300 x 300 (the benchmark in eval/ times 1000 x 1000); no timing here.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> real(0.0, 1.0);
    CostMatrix c(300, 300);
    for (std::size_t i = 0; i < 300; ++i)
        for (std::size_t j = 0; j < 300; ++j) c.at(i, j) = real(rng);
    const Assignment a = solve_assignment(c), b = solve_assignment(c);
    expect_valid(c, a);
    EXPECT_EQ(a.row_to_col, b.row_to_col);
    // A permutation's cost is at least the sum of row minima.
    double lower = 0;
    for (std::size_t i = 0; i < 300; ++i) {
        double m = 1e9;
        for (std::size_t j = 0; j < 300; ++j) m = std::min(m, c.at(i, j));
        lower += m;
    }
    EXPECT_GE(a.total_cost, lower - 1e-9);
    // Identity on a diagonal-dominant matrix.
    CostMatrix d(50, 80, 5.0);
    for (std::size_t i = 0; i < 50; ++i) d.at(i, i + 30) = 1.0;
    const Assignment e = solve_assignment(d);
    for (std::size_t i = 0; i < 50; ++i) EXPECT_EQ(e.row_to_col[i], static_cast<int>(i + 30));
}

}  // namespace
}  // namespace sam::eval
