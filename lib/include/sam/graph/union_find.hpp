#pragma once
// Disjoint sets over the indices 0 .. n-1 (union-find with path halving). The root of a set is
// always its smallest index, so which index names a set does not depend on the order of the
// unions: what is built on it is deterministic.
#include <algorithm>
#include <cstddef>
#include <numeric>
#include <vector>

namespace sam {

template <typename Index>
class DisjointSets {
public:
    explicit DisjointSets(std::size_t n) : m_parent(n) { std::iota(m_parent.begin(), m_parent.end(), Index{0}); }

    Index find(Index a) {
        while (at(a) != a) a = at(a) = at(at(a));
        return a;
    }
    // Joins the sets of a and b; true when they were two.
    bool unite(Index a, Index b) {
        a = find(a);
        b = find(b);
        if (a == b) return false;
        at(std::max(a, b)) = std::min(a, b);
        return true;
    }

private:
    Index& at(Index a) { return m_parent[static_cast<std::size_t>(a)]; }
    std::vector<Index> m_parent;
};

using UnionFind = DisjointSets<int>;

}  // namespace sam
