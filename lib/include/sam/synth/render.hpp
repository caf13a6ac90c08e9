// Renderings of a synthetic world with the ground-truth SAM in each rendering's pixels:
// CAD-like floor-plans, hand-drawn sketches (with a smooth non-metric warp) and
// satellite-like images (docs/synth.md).
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "sam/synth/ground_truth.hpp"
#include "sam/synth/transform.hpp"
#include "sam/synth/world.hpp"

namespace sam::synth {

enum class MapType { floorplan, sketch, satellite };

const char* to_string(MapType type);
// Throws sam::UsageError for an unknown name.
MapType parse_map_type(const std::string& name);

struct RenderOptions {
    int long_side = 1000;  // nominal longer image side, pixels (each map varies around it)
};

struct Rendering {
    MapType type = MapType::sketch;
    cv::Mat image;       // 8-bit BGR
    cv::Mat free_mask;   // 8-bit, 255 where the rendering shows navigable free space
    Transform transform; // world metres -> pixels
    PlacedGroundTruth gt;
};

// Each renderer is deterministic in (world, seed, options); the SAM validates (a renderer
// throws sam::Error if it cannot place the ground truth, which would be a generator bug).
Rendering render_floorplan(const World& world, std::uint64_t seed, const RenderOptions& options = {});
Rendering render_sketch(const World& world, std::uint64_t seed, const RenderOptions& options = {});
Rendering render_satellite(const World& world, std::uint64_t seed, const RenderOptions& options = {});

Rendering render(MapType type, const World& world, std::uint64_t seed, const RenderOptions& options = {});

}  // namespace sam::synth
