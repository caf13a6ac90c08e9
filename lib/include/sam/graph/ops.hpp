// Whole-graph operations used by editing and by map-reading post-processing.
#pragma once

#include <cstddef>

#include "sam/graph/sam.hpp"

namespace sam {

// The heading slot at `at` for travelling towards `towards`: the slot whose go-forward
// heading (slot_heading) points most nearly that way; with no heading known at `at`, the
// lowest slot in which `behaviour` is still free (0 when both are).
int slot_towards(const Sam& sam, NodeId at, NodeId towards, int behaviour);

// Adds every missing reverse edge (v -> u for an edge u -> v) with the reversed behaviour and
// the slot from slot_towards. Returns how many edges it added. Existing edges are untouched.
std::size_t make_bidirectional(Sam& sam);

// How the SAM falls apart: its pieces (weakly connected components), the largest one's node
// count, and the destinations without any edge. A plan whose rooms all connect reads as one piece.
struct Pieces {
    std::size_t count = 0;
    std::size_t largest = 0;
    std::size_t lone_destinations = 0;
};
Pieces pieces(const Sam& sam);

}  // namespace sam
