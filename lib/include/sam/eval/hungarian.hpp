// Minimum-cost assignment on a rectangular cost matrix (Kuhn-Munkres with potentials,
// shortest augmenting paths; O(n^2 m) for an n x m matrix with n <= m).
#pragma once

#include <cstddef>
#include <vector>

namespace sam::eval {

// A dense rows x cols matrix of costs, row-major.
class CostMatrix {
public:
    CostMatrix() = default;
    CostMatrix(std::size_t rows, std::size_t cols, double fill = 0.0)
        : m_rows(rows), m_cols(cols), m_data(rows * cols, fill) {}

    std::size_t rows() const { return m_rows; }
    std::size_t cols() const { return m_cols; }
    double& at(std::size_t r, std::size_t c) { return m_data[r * m_cols + c]; }
    double at(std::size_t r, std::size_t c) const { return m_data[r * m_cols + c]; }
    const std::vector<double>& data() const { return m_data; }

private:
    std::size_t m_rows = 0, m_cols = 0;
    std::vector<double> m_data;
};

struct Assignment {
    std::vector<int> row_to_col;  // -1 = row unassigned (only when rows > cols)
    std::vector<int> col_to_row;  // -1 = column unassigned (only when cols > rows)
    double total_cost = 0.0;      // sum of the assigned costs
};

// Assigns min(rows, cols) rows to distinct columns with the least total cost. Every row (when
// rows <= cols) or every column (when cols < rows) is assigned. Deterministic: ties go the
// same way on every run. Throws std::invalid_argument when a cost is not finite.
Assignment solve_assignment(const CostMatrix& cost);

}  // namespace sam::eval
