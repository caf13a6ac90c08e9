// Post-processing of a read that respects the map (no LibTorch): edges must run through free
// space, turn labels must agree with the turn's side, and changepoints that no edge reaches are
// dropped. SYSTEM.md section 3, "Post-processing"; eval/README.md has what each step buys.
#pragma once

#include <cstddef>
#include <string_view>

#include <opencv2/core.hpp>

#include "sam/graph/sam.hpp"

namespace sam::edges {

struct FreeSpaceOptions {
    int ink_threshold = 100;  // grey level (0-255) below which a pixel is ink: a wall or a drawn line
    int dilate_px = 1;        // ink is grown by this much, so that thin diagonal strokes stay closed
    int cell_px = 2;          // side of the search grid's cells, map px; a cell holding ink is blocked
    double snap_px = 12;      // an end inside ink moves to the nearest free cell this close
};

// The map's free space (no ink) on a coarse grid, and shortest paths through it.
class FreeSpace {
public:
    FreeSpace() = default;
    // bgr: 8-bit, 1, 3 or 4 channels. Throws std::invalid_argument for another depth or an
    // option out of range.
    explicit FreeSpace(const cv::Mat& bgr, const FreeSpaceOptions& options = {});

    bool empty() const { return m_blocked.empty(); }
    int cell_px() const { return m_cell; }
    double blocked_fraction() const;
    bool blocked(cv::Point2d p) const;  // the cell of map point p holds ink (outside the map: blocked)

    // Length (map px) of the shortest 8-connected path from a to b through free cells, or +inf
    // when none is at most max_length long. NaN when an end lies in ink with no free cell within
    // snap_px (the map cannot tell).
    double path_length(cv::Point2d a, cv::Point2d b, double max_length) const;

    // path_length over the straight distance (at least 1; ends closer than two cells: 1), +inf when
    // the detour is longer than max_ratio, NaN when path_length is.
    double detour(cv::Point2d a, cv::Point2d b, double max_ratio) const;

private:
    bool snap(int& cx, int& cy) const;
    cv::Mat m_blocked;  // CV_8U per cell: 1 = ink
    int m_cell = 2;
    double m_snap = 12;
};

// Corridor completion (complete_corridors): the edge networks see a window around each node and
// miss long go-forward edges between junctions (on the sketch tuning maps 116 of 904 annotated
// edges joined two found nodes and were go-forward but not predicted; eval/README.md).
struct CorridorOptions {
    double max_angle_deg = 60.0;     // the line within this of each end's slot heading
    double end_skip_px = 8.0;        // ink this close to an end does not count (nodes sit by walls)
    double node_clearance_px = 12.0; // no third node this close to the line between the ends
};

struct RefineOptions {
    // Candidate edges whose free path is longer than max_detour times their length are dropped
    // (0 = no free-space check). On the 7 reference sketches every annotated edge has a free path
    // at most 1.5 times its length.
    double max_detour = 2.0;
    FreeSpaceOptions space;
    // Swap turn-left and turn-right where the edge lies clearly on the other side of its slot's
    // heading (sam::slot_heading: from the node's go-forward edges): |sin| of the angle above this.
    // Off by default: measured end to end it is neutral (sketch validation C F1 +.003 / -.006,
    // satellite +.012 / -.009): the networks rarely mix up the two sides.
    bool turn_sides = false;
    double side_threshold = 0.35;
    // Remove changepoints that no edge reaches (a changepoint with no behaviour is no place to
    // switch behaviour); only for predicted nodes, never for given ones.
    bool drop_isolated = true;
    // Join nodes that face each other down a free straight corridor (complete_corridors); needs
    // the free-space check's map, so off where that is (satellite maps, line sketches).
    bool corridors = true;
    CorridorOptions corridor;
};

// Nodes of sam whose position is blocked. Walls are ink and nodes sit between them: where most
// nodes lie on ink, the drawing's lines are the paths themselves (a line sketch of routes) and
// free space says nothing about the edges.
std::size_t nodes_on_ink(const FreeSpace& space, const Sam& sam);

// Defaults per map type (measured end to end on validation maps, eval/README.md): sketches ink
// below grey 100; floor-plans below 50 (door swings, stair hatching and labels are lighter than
// walls); satellite maps have no ink walls, so no free-space check and no dropping there.
RefineOptions refine_defaults(std::string_view map_type);

// Relabels turn edges whose side disagrees with the geometry (see RefineOptions::turn_sides),
// where the other turn is free in that slot. Returns the number relabelled.
std::size_t correct_turn_sides(Sam& sam, double side_threshold);

// Adds go-forward edges both ways between node pairs u, v that face each other along a straight
// line through free space: at u a heading slot with no go-forward edge whose heading (the mean of
// the directions its out-edges imply, go-forward counted twice; a slot without edges: the other
// slot's reversed) lies within max_angle_deg of u -> v, and the same at v towards u; a destination
// counts when it has no edge at all. No edge joins them yet, no free cell of the line is ink (but
// within end_skip_px of an end), and no other node lies within node_clearance_px of it. Pairs are
// taken shortest first, each slot once; changepoints without edges take part in none. Returns the
// number of edges added (ids "c<k>" and "c<k>r").
std::size_t complete_corridors(Sam& sam, const FreeSpace& space, const CorridorOptions& options = {});

// Removes changepoints with neither in- nor out-edges. Returns the number removed.
std::size_t drop_isolated_changepoints(Sam& sam);

}  // namespace sam::edges
