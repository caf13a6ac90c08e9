#include "sam/eval/hungarian.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sam::eval {

namespace {

// The shortest-augmenting-path Hungarian algorithm with row and column potentials
// (Kuhn-Munkres as refined by Jonker-Volgenant / Tomizawa): n rows into m >= n columns.
// a(i, j) gives the cost of row i, column j (0-based). Returns the column of each row.
template <class CostFn>
std::vector<int> solve_rows_le_cols(std::size_t n, std::size_t m, CostFn a) {
    const double inf = std::numeric_limits<double>::infinity();
    // 1-based with a virtual column 0 that holds the row being inserted.
    std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0), minv(m + 1);
    std::vector<std::size_t> p(m + 1, 0), way(m + 1, 0);
    std::vector<char> used(m + 1);
    // Start (as Jonker-Volgenant do) from row reduction and a greedy matching on the zero
    // reduced costs: feasible potentials with tight matched pairs, so only the rows left over
    // need augmenting paths. Matrices with many ties (integer costs) would otherwise walk long
    // zero-cost paths for every row.
    std::vector<char> row_done(n + 1, 0);
    for (std::size_t i = 1; i <= n; ++i) {
        double mn = inf;
        for (std::size_t j = 1; j <= m; ++j) mn = std::min(mn, a(i - 1, j - 1));
        u[i] = mn;
        for (std::size_t j = 1; j <= m; ++j)
            if (p[j] == 0 && a(i - 1, j - 1) == mn) {
                p[j] = i;
                row_done[i] = 1;
                break;
            }
    }
    for (std::size_t i = 1; i <= n; ++i) {
        if (row_done[i]) continue;
        p[0] = i;
        std::size_t j0 = 0;
        std::fill(minv.begin(), minv.end(), inf);
        std::fill(used.begin(), used.end(), 0);
        do {
            used[j0] = 1;
            const std::size_t i0 = p[j0];
            double delta = inf;
            std::size_t j1 = 0;
            const double ui0 = u[i0];
            for (std::size_t j = 1; j <= m; ++j) {
                if (used[j]) continue;
                const double cur = a(i0 - 1, j - 1) - ui0 - v[j];
                if (cur < minv[j]) {
                    minv[j] = cur;
                    way[j] = j0;
                }
                if (minv[j] < delta) {
                    delta = minv[j];
                    j1 = j;
                }
            }
            for (std::size_t j = 0; j <= m; ++j) {
                if (used[j]) {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
        } while (p[j0] != 0);
        do {
            const std::size_t j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
        } while (j0 != 0);
    }
    std::vector<int> row_to_col(n, -1);
    for (std::size_t j = 1; j <= m; ++j)
        if (p[j] != 0) row_to_col[p[j] - 1] = static_cast<int>(j - 1);
    return row_to_col;
}

}  // namespace

Assignment solve_assignment(const CostMatrix& cost) {
    for (double c : cost.data())
        if (!std::isfinite(c)) throw std::invalid_argument("assignment: cost matrix holds a non-finite cost");
    const std::size_t rows = cost.rows(), cols = cost.cols();
    Assignment out;
    out.row_to_col.assign(rows, -1);
    out.col_to_row.assign(cols, -1);
    if (rows == 0 || cols == 0) return out;
    if (rows <= cols) {
        out.row_to_col = solve_rows_le_cols(rows, cols, [&](std::size_t i, std::size_t j) { return cost.at(i, j); });
        for (std::size_t i = 0; i < rows; ++i) out.col_to_row[static_cast<std::size_t>(out.row_to_col[i])] = static_cast<int>(i);
    } else {
        // Transposed (copied, so that the inner loop reads memory in order): columns become
        // rows, so that the smaller side is the one inserted.
        CostMatrix t(cols, rows);
        for (std::size_t i = 0; i < rows; ++i)
            for (std::size_t j = 0; j < cols; ++j) t.at(j, i) = cost.at(i, j);
        out.col_to_row = solve_rows_le_cols(cols, rows, [&](std::size_t i, std::size_t j) { return t.at(i, j); });
        for (std::size_t j = 0; j < cols; ++j) out.row_to_col[static_cast<std::size_t>(out.col_to_row[j])] = static_cast<int>(j);
    }
    for (std::size_t i = 0; i < rows; ++i)
        if (out.row_to_col[i] >= 0) out.total_cost += cost.at(i, static_cast<std::size_t>(out.row_to_col[i]));
    return out;
}

}  // namespace sam::eval
