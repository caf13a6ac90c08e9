// phi_road: a small fully-convolutional encoder-decoder (U-Net shape) that scores every pixel
// of a satellite map as road or not, and the whole read built on it: road probability ->
// binary mask -> sam::osm::sam_from_mask (the reference's own SAM rules, destinations given).
// Model file type "road" (sam/nn/model_file.hpp). docs/roads.md.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <torch/torch.h>

#include "sam/graph/sam.hpp"
#include "sam/nn/mobilenet.hpp"
#include "sam/osm/from_mask.hpp"

namespace sam::roads {

struct RoadNetOptions {
    std::vector<int> channels{16, 32, 64, 64};  // encoder levels; each after the first halves the size
    nlohmann::json to_json() const;
    // Throws std::invalid_argument on a malformed architecture.
    static RoadNetOptions from_json(const nlohmann::json& j);
    // Input sizes must be multiples of this (2 ^ (levels - 1)).
    int multiple() const { return 1 << (channels.size() - 1); }
};

class RoadNetImpl : public torch::nn::Module {
public:
    explicit RoadNetImpl(const RoadNetOptions& options = {});
    // (N, 3, H, W), H and W multiples of options().multiple() -> road logits (N, 1, H, W).
    torch::Tensor forward(const torch::Tensor& x);
    const RoadNetOptions& options() const { return m_options; }

private:
    RoadNetOptions m_options;
    std::vector<torch::nn::Sequential> m_enc, m_dec;
    torch::nn::Conv2d m_head{nullptr};
};
TORCH_MODULE(RoadNet);

// Inference parameters stored with a road model.
struct RoadModelParams {
    double input_scale = 1.0;    // the map is resized by this before scoring
    double threshold = 0.5;      // road probability above which a pixel is road
    double road_width_px = 0.0;  // road width for from-mask at the model's scale; 0 = estimate
    double positive_px = 3.0;    // training: pixels within this of an annotated edge are road
    double ignore_px = 6.0;      // ... and between positive_px and this, not scored
    // Training: the target is the network of junction centres (each cluster of changepoints
    // joined by turns collapsed to its centre), not the SAM's own edges: the centre lines of
    // a floor-plan's corridors or a sketch's streets, whose clusters span a corridor's width.
    bool centre_lines = false;
    // Reading: arm offsets from the width of the map's free space (pixels brighter than
    // free_threshold) around each road, not from the mask (osm::FromMaskOptions::free_space).
    bool free_space_width = false;
    int free_threshold = 128;
    double node_k = 0.0;  // from-mask's node_k; 0 = its default
    // Reading: gaps in the mask bridged (osm::FromMaskOptions::bridge_gap_k; 0 = never). A join
    // may run where the road probability is above bridge_threshold (< 0: nowhere) or, with
    // bridge_free_space and free_space_width, through the free space.
    double bridge_k = 0.0;
    double bridge_threshold = -1.0;
    bool bridge_free_space = true;
    // sam-read's default sketch read: the road read is kept when it is at most this many pieces
    // (weakly connected components; 0 = any number), else the node and edge networks read the
    // map. Models whose card does not say keep one piece only (session 13's rule).
    int keep_pieces = 1;
    // sam-read's default read: when this model's read is not kept (its mask holds no road the
    // destinations reach, or more pieces than keep_pieces on a sketch), the road model of this
    // file name, in the same folder, reads the map instead (a chain ends at a model without
    // one: the node and edge networks for a sketch, the error otherwise). Empty: none.
    std::string fallback;
    nlohmann::json to_json() const;
    static RoadModelParams from_json(const nlohmann::json& j);
};

struct RoadModel {
    RoadNet net{nullptr};
    RoadModelParams params;
    nlohmann::json card;

    void save(const std::string& path, bool overwrite = true);
    // Throws IoError / FormatError (wrong file, type, version, architecture, weights).
    static RoadModel load(const std::string& path);
};

// An 8-bit BGR image -> the network's input tensor (1, 3, H', W'), H', W' padded (reflected)
// up to the model's multiple; rgb in [-0.5, 0.5].
torch::Tensor road_input(const cv::Mat& bgr, int multiple);

// How road_probability bounds its memory: the U-Net's feature maps at full resolution take about
// 1 KB a pixel (a 4000 x 1862 map 7.6 GB in one pass), so a map of more than whole_max_pixels
// (at the model's input scale) is scored in tiles of tile_px squared, each with margin_px of
// the map around it as context (a multiple of the model's 8 so that pooling lines up; more than
// the network's reach, so a tiled map scores as a whole one does, to float rounding).
struct RoadTiling {
    double whole_max_pixels = 2048.0 * 2048.0;
    int tile_px = 1024;
    int margin_px = 128;
};

// Road probability (CV_32F, 0..1) at the image's own size: resized by the model's input
// scale, scored in one pass (or in tiles, above), resized back.
cv::Mat road_probability(const cv::Mat& image, RoadModel& model, const RoadTiling& tiling = {});

struct RoadReadOptions {
    double threshold = -1;                 // < 0 = the model's
    std::vector<cv::Point2d> destinations;  // native pixels; empty = every end is one
    osm::FromMaskOptions from_mask;        // road_width_px 0 = the model's (scaled), destinations set here
};

struct RoadReadResult {
    Sam sam;
    cv::Mat mask;  // the binary road mask the SAM was read from (native size, 0 / 255)
    osm::FromMaskStats stats;
    int free_threshold = -1;  // with free_space_width: the grey level above which pixels were free
    int grey_plateau = -1;    // the mid grey that raised it (free_space_threshold), -1 = none
};

// The grey level above which a pixel of a plan counts as free space: base (the card's
// free_threshold), raised to just above the brightest large plateau of one grey between base and
// 240 (a grey level and its 2 neighbours either side holding 10% of the pixels or more, peaking
// at that level, with 5% of the pixels brighter by 6 or more, the free space): an occupancy grid's unknown cells (map_server's 205, 128-230 in other maps) or
// a plan's grey fill outside the building or in its walls, which are not free space. plateau
// (optional): that grey, -1 when none raised it.
int free_space_threshold(const cv::Mat& grey, int base, int* plateau = nullptr);

// The whole read: probability -> mask (native size) -> sam_from_mask. Throws Error when the
// mask holds no road.
RoadReadResult read_with_roads(const cv::Mat& image, RoadModel& model, const RoadReadOptions& options);

// The training target of an annotated map: 1 within positive_px of an edge, 0.5 (not scored)
// up to ignore_px, 0 elsewhere (CV_32F, the map's size).
// With centre_lines, the edges between cluster centres instead (centre_lines below).
cv::Mat road_target(const Sam& sam, cv::Size size, double positive_px, double ignore_px, bool centre_lines = false);

// The SAM's junction network: each cluster (changepoints joined by turn-left / turn-right
// edges) collapsed to its centre, the point nearest (least squares) to the lines of its arms'
// edges that leave the cluster (their mean when those are parallel or the point lies far
// off); the segments are the edges between clusters, once per pair.
std::vector<std::pair<cv::Point2d, cv::Point2d>> centre_line_segments(const Sam& sam);

}  // namespace sam::roads
