// Renderings of a synthetic world with the ground-truth SAM in each rendering's pixels:
// CAD-like floor-plans, hand-drawn sketches (with a smooth non-metric warp) and
// satellite-like images (docs/synth.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sam/synth/ground_truth.hpp"
#include "sam/synth/transform.hpp"
#include "sam/synth/world.hpp"

namespace sam::synth {

enum class MapType { floorplan, sketch, satellite };

const char* to_string(MapType type);
// Throws sam::UsageError for an unknown name.
MapType parse_map_type(const std::string& name);

// How a floor-plan is drawn (docs/synth.md). The first three are the classic CAD mix that
// sam-synth draws by default (filled 40%, outlined 30%, colour 30%); the others bring the
// generator closer to real drawings and robot maps (issue 15):
// - occupancy: a robot's occupancy grid as ROS map_server writes it: white free space, black
//   occupied cells along the walls (ragged, with gaps), grey unknown outside, scan clutter.
// - grey: walls filled in mid grey, floors textured with tiles or boards.
// - thin: thin-line CAD in light greys or pastels on white (outlined walls one pixel wide),
//   furnished throughout, tiled wet rooms.
enum class FloorplanStyle { filled, outlined, colour, occupancy, grey, thin };

const char* to_string(FloorplanStyle style);
// A comma-separated list of style names, or "all" or "classic" (the first three). Throws
// sam::UsageError naming an unknown style.
std::vector<FloorplanStyle> parse_floorplan_styles(const std::string& list);

struct RenderOptions {
    // Floor-plan styles to draw from, each equally likely; empty = the classic mix above, which
    // keeps every map of the default generator byte for byte as it was.
    std::vector<FloorplanStyle> floorplan_styles;
    int long_side = 1000;  // nominal longer image side, pixels (each map varies around it)
    // Stop once the ground truth is placed: the SAM (with the image size) as the full
    // rendering would have it, but no image and no mask. For checks over many seeds.
    bool layout_only = false;
};

// How a rendering's layout was simplified so that its ground truth keeps the placement rules
// (PlacementError), recorded in the SAM's provenance. All zero / -1 when it needed nothing.
struct LayoutRetry {
    int rounds = 0;           // times the renderer's layout sequence started over
    int closed_rooms = 0;     // rooms drawn without their door (their door stays in the world)
    double min_gap_px = -1;   // the node gap it had to relax to; -1 = the renderer's own
    int added_px = 0;         // columns and rows added to the image (satellite)
};

struct Rendering {
    MapType type = MapType::sketch;
    cv::Mat image;       // 8-bit BGR
    cv::Mat free_mask;   // 8-bit, 255 where the rendering shows navigable free space
    Transform transform; // world metres -> pixels
    PlacedGroundTruth gt;
    LayoutRetry retry;
    std::string style;   // floor-plans: the FloorplanStyle drawn (to_string); empty otherwise
};

// Each renderer is deterministic in (world, seed, options); the SAM validates. Layout
// constants in pixels (margins, node gap, ...) shrink in proportion below a long side of
// 1000 px. Where the ground truth cannot keep its spacing at the rendering's resolution,
// the renderer simplifies the layout deterministically (doors left out, then a smaller
// node gap; Rendering::retry says how); it throws sam::Error only if even that fails, which
// would be a generator bug.
Rendering render_floorplan(const World& world, std::uint64_t seed, const RenderOptions& options = {});
Rendering render_sketch(const World& world, std::uint64_t seed, const RenderOptions& options = {});
Rendering render_satellite(const World& world, std::uint64_t seed, const RenderOptions& options = {});

Rendering render(MapType type, const World& world, std::uint64_t seed, const RenderOptions& options = {});

}  // namespace sam::synth
