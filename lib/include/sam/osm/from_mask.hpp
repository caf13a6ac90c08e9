// Ground-truth SAM from a binary road mask (aerial road segmentation, or sam-synth --masks):
// clean the mask, skeletonise it (Zhang-Suen, staircases thinned to 8-connected lines), turn
// the skeleton into a road network (junction clusters, crossroads split by the skeleton merged
// again, ends, exits at the image border, pruned spurs, per-road widths from the distance
// transform) and place the SAM exactly as the OSM ground truth does (build_sam:
// arm changepoints, cluster edges by turn angle, go-forward road edges, destinations at
// dead ends and exits, heading slots by the documented rule). docs/osm.md, "From a mask".
#pragma once

#include <opencv2/core.hpp>

#include "sam/graph/sam.hpp"
#include "sam/osm/osm.hpp"

namespace sam::osm {

struct FromMaskOptions {
    int threshold = 127;  // mask pixels above it are road (any channel count; grey = mean)
    int open_px = 1;      // radius of the morphological opening (specks, thin bridges); 0 = none
    int close_px = 2;     // radius of the closing (cracks, small gaps); 0 = none
    // Road components smaller than this (px^2) are dropped; holes smaller are filled.
    // < 0 = auto: 3 x and 2 x the squared road width.
    double min_area_px = -1.0;
    double min_hole_px = -1.0;
    // Typical road width (px): scales the automatic thresholds and the corner window.
    // 0 = auto: median of 2 x distance transform - 1 over the skeleton.
    double road_width_px = 0.0;
    // Arm changepoints sit node_k x the widest arm's width from a junction or corner centre
    // (sam-synth's satellite worlds use 1.2-1.7).
    double node_k = 1.45;
    double arm_fraction = 0.4;  // ... at most this fraction of the arm (as build_sam)
    // Spurs (branches to a dead end) shorter than this are skeleton noise; < 0 = auto: the
    // road width. Branches to the image border are kept down to half of it.
    double min_branch_px = -1.0;
    // Skeleton junction pixels joined by a chain shorter than this are one junction (the
    // little triangles thinning leaves). Larger values also merge the two T's a crossroad
    // skeleton sometimes splits into, but measured on the generated maps they cost more than
    // they gain (docs/osm.md): merge_collinear_k below merges those pairs selectively.
    // < 0 = auto: the road width.
    double merge_px = 2.0;
    // Two junctions joined by a chain shorter than merge_collinear_k x the road width whose
    // outer arms all pass within merge_residual_k x the width of one point (lines fitted to
    // the arm pixels merge_arm_from_k .. merge_arm_to_k widths out) are one crossroad that
    // the skeleton split, centred at that point. 0 = never.
    double merge_collinear_k = 1.5;
    double merge_residual_k = 0.5;
    double merge_arm_from_k = 1.0;
    double merge_arm_to_k = 4.0;
    double corner_angle_deg = 45.0;  // bends at least this sharp become two-node corners; 0 = none
    // The bend is measured between chords this long on each side of a skeleton vertex
    // (longer than the skeleton's pixel jitter); < 0 = auto: corner_window_k x road width.
    double corner_window_px = -1.0;
    double corner_window_k = 3.0;
    double max_deviation_px = 0.0;   // waypoints on curves straying farther (px); 0 = none
    double turn_threshold_deg = 45.0;
    double uturn_deg = 160.0;
    // An end within this many pixels of the image border is an exit (boundary destination).
    double border_px = 2.0;
    // Destinations the SAM must end at (pixels; a user's destinations, as sam-read takes
    // them). Each snaps to the nearest free road end within destination_snap_px (moved onto
    // the destination), else to the nearest road point within it (the road is cut there); then
    // road ends that are no destination are pruned, repeatedly, and road components that hold
    // no destination are dropped: the SAM is the part of the mask's network the destinations
    // span. Empty: every dead end and exit is a destination.
    std::vector<cv::Point2d> destinations;
    double destination_snap_px = -1.0;  // < 0 = auto: 4 x the road width
    // The map's free space (CV_8U, the mask's size, non-zero = free), or empty. Given, the arm
    // offsets come from the width of the free space around each road instead of the mask's:
    // for a mask that marks centre lines at a fixed width (a floor-plan's corridors, a
    // sketch's streets), the corridor between the walls is what the reference's rule
    // measures. Each road's width is 2 x the median (over its line) of the free-space
    // distance transform's local maximum within the mask's road width; a cluster takes the
    // upper median of its arms' widths (a door's stem into a wide room does not set a
    // junction's offset).
    cv::Mat free_space;
    // With free_space: a destination too far from every road to snap is joined by a spur to
    // the road point that a walk through the free space from it reaches first, within this
    // many pixels (a room's destination through its door to the corridor). < 0 = auto: 25 x
    // the road width; 0 = never.
    double destination_spur_px = -1.0;
    // Gaps in roads (a road the mask breaks into two stubs, a corridor broken where the ink is
    // doubled): a road end at least a road width from the border, on a branch at least a road
    // width long, is joined by a straight road of the mask's width to the nearest other road
    // within bridge_gap_k road widths and bridge_angle_deg of its heading, when the join runs
    // through `bridge_through` (non-zero; empty: free_space, both empty: anywhere) for all but
    // a tenth of its length off the road, and the road it meets is not reached from the end
    // along the skeleton within 3 x the join (a bend of the same road). 0 = never.
    double bridge_gap_k = 0.0;
    double bridge_angle_deg = 30.0;
    cv::Mat bridge_through;

    // false with a message when a value is out of range.
    bool is_valid(std::string* error) const;
};

struct FromMaskStats {
    double road_width_px = 0.0;  // the width used (given or estimated)
    double arm_width_px = 0.0;   // median arm width the offsets came from (free space, or the mask)
    std::size_t road_pixels = 0, skeleton_pixels = 0;
    std::size_t dropped_components = 0, filled_holes = 0, pruned_spurs = 0;
    std::size_t merged_crossroads = 0;  // junction pairs merged into one crossroad (merge_collinear_k)
    std::size_t bridged_gaps = 0;       // road ends joined across a gap (FromMaskOptions::bridge_gap_k)
    // Destinations given (FromMaskOptions::destinations): snapped to a road end / cut into a
    // road / farther than the snap distance from any road (left out of the SAM).
    std::size_t destinations_at_ends = 0, destinations_on_roads = 0, destinations_unsnapped = 0;
    std::size_t destinations_by_spur = 0;  // joined by a spur through the free space (FromMaskOptions::free_space)
    // Snapped, but alone in their piece of the road network (pruned back to nothing, as no
    // other destination holds it) and no walk through the free space reaches the rest: left out.
    std::size_t destinations_isolated = 0;
    std::size_t pruned_roads = 0;  // roads pruned because they lead to no destination
    std::size_t junctions = 0, corners = 0, dead_ends = 0, exits = 0;
    SamBuildStats build;
};

// The road network of a mask, in pixels (GeoPoint mx/my = px/py): junction nodes carry their
// arm offset (node_k x widest arm), ends are dead_end or boundary nodes (boundary ends moved
// half a road width inside the border, as sam-synth places exits), bends are split off by
// simplify_road_network. Throws Error when the mask holds no road.
RoadNetwork road_network_from_mask(const cv::Mat& mask, const FromMaskOptions& options = {},
                                   FromMaskStats* stats = nullptr);

// The SAM of a mask (road_network_from_mask + build_sam), image size set from the mask,
// map_type satellite, not georeferenced. Deterministic. Throws Error (no road) and
// std::invalid_argument (options not valid, empty mask).
Sam sam_from_mask(const cv::Mat& mask, const FromMaskOptions& options = {}, FromMaskStats* stats = nullptr);

// The cleaned binary mask (0 / 255) and its Zhang-Suen skeleton (0 / 255), for drawing and
// tests. width_px is the road width used for the automatic thresholds (0 = estimate it).
cv::Mat clean_road_mask(const cv::Mat& mask, const FromMaskOptions& options, double width_px,
                        FromMaskStats* stats = nullptr);
cv::Mat thin_zhang_suen(const cv::Mat& binary);

}  // namespace sam::osm
