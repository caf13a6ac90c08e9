// A small synthetic SAM for exact-count tests: a 4 x 3 lattice of changepoints 100 px apart
// (far beyond any matching radius), every lattice edge stored in both directions, plus two
// destinations hanging off corner nodes.
#pragma once

#include "sam/graph/sam.hpp"

namespace sam::test {

inline Sam lattice_sam(const std::string& map_type = "sketch") {
    Sam s;
    s.props().map_type = map_type;
    s.props().image_width = 600;
    s.props().image_height = 500;
    constexpr int cols = 4, rows = 3;
    auto at = [](int c, int r) { return static_cast<NodeId>(r * cols + c); };
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) s.add_node(NodeKind::changepoint, 100.0 + 100.0 * c, 100.0 + 100.0 * r);
    // Horizontal pairs go forward; vertical pairs: down is a left turn, up is a right turn
    // (arbitrary but distinct, so that behaviour flips are visible).
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c + 1 < cols; ++c) {
            s.add_edge(at(c, r), at(c + 1, r), 1, 0);
            s.add_edge(at(c + 1, r), at(c, r), 1, 1);
        }
    for (int r = 0; r + 1 < rows; ++r)
        for (int c = 0; c < cols; ++c) {
            s.add_edge(at(c, r), at(c, r + 1), 0, 0);
            s.add_edge(at(c, r + 1), at(c, r), 2, 1);
        }
    const NodeId d0 = s.add_node(NodeKind::destination, 50.0, 50.0);
    const NodeId d1 = s.add_node(NodeKind::destination, 450.0, 350.0);
    s.add_edge(d0, at(0, 0), 1, 0);
    s.add_edge(at(0, 0), d0, 1, 1);
    s.add_edge(d1, at(3, 2), 1, 0);
    s.add_edge(at(3, 2), d1, 1, 1);
    return s;
}

// 12 changepoints, 2 destinations; 2*9 horizontal + 2*8 vertical + 4 destination edges.
inline constexpr std::size_t lattice_changepoints = 12;
inline constexpr std::size_t lattice_edges = 18 + 16 + 4;

inline std::size_t degree(const Sam& s, NodeId v) {
    return boost::out_degree(v, s.graph()) + boost::in_degree(v, s.graph());
}

}  // namespace sam::test
