// Ground-truth SAMs derived exactly from a world's geometry, with the semantics of the
// reference annotations (SYSTEM.md sections 1-2, docs/synth.md):
// - every junction (degree >= 3), corner (degree 2) and door is a cluster of changepoints,
//   one on each arm at about node_k corridor widths from the centre (measured in the
//   rendering, so that a warped sketch keeps the pattern); inside a cluster, arm nodes are
//   joined by turn-left / go-forward / turn-right according to the turn geometry;
// - consecutive clusters along a corridor are joined by go-forward edges;
// - dead ends, exits and rooms end in destination nodes (out-degree 1, heading slot 0);
// - every edge is stored both ways (the reverse of turn-left is turn-right).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "sam/error.hpp"
#include "sam/graph/sam.hpp"
#include "sam/synth/transform.hpp"
#include "sam/synth/world.hpp"

namespace sam::synth {

// Where a ground-truth node sits, independent of any rendering.
struct GtNode {
    NodeKind kind = NodeKind::changepoint;
    // On a corridor at rendered distance node_k * width from a cluster centre at arclength
    // s_centre, towards b (dir = +1) or a (dir = -1); corridor = -1 for a fixed point.
    int corridor = -1;
    double s_centre = 0.0;
    int dir = 1;
    double width = 0.0;      // metres; the rendered distance is k * width in pixels
    double k = -1.0;         // distance factor; negative = the world's node_k
    Vec2 fixed{0, 0};        // world position when corridor == -1
    Vec2 axis{1, 0};         // world unit vector: outward heading (away from its cluster centre)
    int cluster = -1;        // index into GroundTruth::centres, -1 = none (destination)
    int door = -1;           // index into World::doors for the four nodes of a door cluster
    std::string role;        // "arm", "corner", "door", "door-stem", "dead-end", "exit", "room"
};

struct GtEdge {
    int src = 0;
    int dst = 0;
    int behaviour = 1;   // DECISION index: 0 turn-left, 1 go-forward, 2 turn-right
    int sign = 1;        // heading at src: +1 along the node axis, -1 against it
    int via = -1;        // cluster centre passed (inside-cluster edge), -1 for corridor edges
};

struct GroundTruth {
    std::vector<GtNode> nodes;
    std::vector<GtEdge> edges;
    std::vector<Vec2> centres;  // cluster centres (junctions, corners, door centres), world
    // Per corridor, the nodes on it in arclength order (placement checks this order).
    std::vector<std::vector<int>> chains;
};

// Behaviours (DECISION indices) from arm `from` to every other arm of a cluster whose arms
// leave the centre in the world directions `arms` (y up): the assignment of distinct
// behaviours to the other arms that best matches turn angles +90 (left), 0, -90 (right).
// Result[j] = -1 for j == from. At most 3 other arms.
std::vector<int> assign_behaviours(const std::vector<Vec2>& arms, int from);

// Topological ground truth of a world. Deterministic; throws sam::Error when the world
// breaks the generator's guarantees (which would be a generator bug).
GroundTruth derive_ground_truth(const World& world);

// A placed ground truth: the SAM in a rendering's pixels.
struct PlacedGroundTruth {
    Sam sam;
    std::vector<Vec2> world;     // world position of each node (node order of sam)
    std::vector<Vec2> via;       // pixel position of each edge's cluster centre (edge order
                                 // of sam.edges()), NaN for corridor edges
};

struct PlaceOptions {
    double min_gap_px = 6.0;     // consecutive nodes along a corridor at least this far apart
    // With an image size (> 0), a node the validator would find outside the image
    // (sam::inside_image) is moved along its corridor, towards its cluster's other side, until
    // it lies at least border_px inside (a road end where the road leaves the map at a shallow
    // angle); nodes already inside stay where they are.
    int image_width = 0, image_height = 0;
    double border_px = 1.0;
};

// Placement broke a rule (spacing, order along a corridor, a node outside the image).
// conflicts() lists every broken rule as the pair of ground-truth node indices involved
// (a == b for a rule about one node), so that a renderer can leave out the features they
// belong to (doors) and place again; what() describes the first.
class PlacementError : public Error {
public:
    PlacementError(const std::string& what, std::vector<std::pair<int, int>> conflicts)
        : Error(what), m_conflicts(std::move(conflicts)) {}
    const std::vector<std::pair<int, int>>& conflicts() const { return m_conflicts; }

private:
    std::vector<std::pair<int, int>> m_conflicts;
};

// Places the nodes through the transform, assigns heading slots in pixel space (slot 0 =
// heading whose upright angle lies in [-150, 30) degrees, i.e. roughly east / south-east /
// south: the satellite reference uses south-going slot 0; destinations always 0) and builds
// the SAM. Node ids n0.., edge ids e0... Node geo_x/geo_y = world metres. Throws
// PlacementError when the placement breaks the spacing (a warp too strong, features finer
// than the rendering's resolution) or leaves a node outside the image: callers retry with
// another warp or a simpler world.
PlacedGroundTruth place_ground_truth(const GroundTruth& gt, const World& world, const Transform& transform,
                                     const PlaceOptions& options = {});

// Slot of a pixel-space heading (x right, y down) under the rule above.
int heading_slot(const Vec2& pixel_heading);

}  // namespace sam::synth
