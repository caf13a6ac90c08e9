// The T junction the nav tests drive on (image y down):
//
//   W ----- w ----- e ----- E     W, E, S destinations; w, e, s changepoints
//                s
//                |
//                S
//
// Slot 0 heads east or south, slot 1 west or north (the synth rule). Edge ids are the two node
// ids joined ("we" is w -> e).
#pragma once

#include <map>
#include <string>

#include "sam/graph/sam.hpp"

namespace sam::test {

constexpr int L = 0, F = 1, R = 2;  // the DECISION behaviour set

struct Junction {
    Sam sam;
    std::map<std::string, NodeId> n;
    void node(const std::string& id, NodeKind k, double x, double y) { n[id] = sam.add_node(k, x, y, id); }
    void edge(const std::string& a, const std::string& b, int beh, int slot) {
        sam.add_edge(n[a], n[b], beh, slot, a + b);
    }
    EdgeId e(const std::string& a, const std::string& b) const { return *sam.find_edge(n.at(a), n.at(b)); }
    Junction() {
        node("W", NodeKind::destination, 0, 100);
        node("w", NodeKind::changepoint, 80, 100);
        node("e", NodeKind::changepoint, 120, 100);
        node("E", NodeKind::destination, 200, 100);
        node("s", NodeKind::changepoint, 100, 120);
        node("S", NodeKind::destination, 100, 200);
        // corridor ends
        edge("W", "w", F, 0);
        edge("w", "W", F, 1);
        edge("E", "e", F, 0);
        edge("e", "E", F, 0);
        edge("S", "s", F, 0);
        edge("s", "S", F, 0);
        // inside the junction: heading east at w, forward to e and right to s
        edge("w", "e", F, 0);
        edge("w", "s", R, 0);
        // heading west at e: forward to w, left to s
        edge("e", "w", F, 1);
        edge("e", "s", L, 1);
        // heading north at s: left to w, right to e
        edge("s", "w", L, 1);
        edge("s", "e", R, 1);
    }
};

}  // namespace sam::test
