// phi_edge's input: the K nearest neighbours of a node and the crop of the map around it with
// the neighbours rasterised (SYSTEM.md section 3, "Edge prediction").
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>

namespace sam::edges {

struct NodePoint {
    double x = 0.0;  // pixel column
    double y = 0.0;  // pixel row (y down)
    bool destination = false;
};

// How neighbours enter the network.
enum class Encoding {
    // The paper: one (3+K)-channel input per node, channel 3+k holding neighbour k.
    stacked,
    // The reference code: K 4-channel inputs per node, channel 3 holding one neighbour.
    per_neighbour,
};
const char* to_string(Encoding e);
Encoding parse_encoding(const std::string& text);  // throws std::invalid_argument

// One crop scale of phi_edge.
struct CropOptions {
    int window = 200;          // side of the square map window, map pixels
    int input_size = 64;       // side of the network input, pixels (window is resized to it)
    int k = 10;                // neighbours per node
    double min_distance = 0;   // neighbours nearer than this (map px) are left to smaller scales
    double mark_radius = 1.5;  // radius of a neighbour's disc, input pixels
    Encoding encoding = Encoding::stacked;

    // Map pixels per input pixel.
    double map_per_input() const { return static_cast<double>(window) / input_size; }
};

// A neighbour of a node in the crop's frame.
struct Neighbour {
    int index = -1;    // into the node list
    double u = 0.0;    // position in the network input, pixels
    double v = 0.0;
    bool destination = false;
};

// Geometric augmentation of one crop: rotation about the node, extra scale, left-right mirror,
// and a shift of the crop centre (map pixels). The identity is the default.
struct CropTransform {
    double rotation_rad = 0.0;  // counter-clockwise in the upright image
    double scale = 1.0;         // > 1 shows more of the map
    bool mirror = false;
    double shift_x = 0.0;
    double shift_y = 0.0;
};

// The (up to) K nearest other nodes of node `center` (by Euclidean distance, ties by index),
// at distance >= min_distance, that fall inside the crop after `t`; nearer ones first. Nodes
// outside the crop are dropped (not replaced by further ones, so that the set does not depend
// on the augmentation more than the crop itself does).
std::vector<Neighbour> select_neighbours(const std::vector<NodePoint>& nodes, int center, const CropOptions& o,
                                         const CropTransform& t = {});

// The map image downscaled for a crop scale (INTER_AREA, so thin strokes survive), to be
// passed to render_input: computed once per map and scale.
cv::Mat prepare_map(const cv::Mat& bgr, const CropOptions& o);

// The network input for node `center` with its neighbours: stacked -> (3+K, S, S);
// per_neighbour -> (K, 4, S, S) (rows beyond the neighbour count are zero). RGB in [0, 1], zero
// outside the map; a changepoint neighbour is a disc of 1.0, a destination of 0.5.
// `prepared` comes from prepare_map with the same options.
torch::Tensor render_input(const cv::Mat& prepared, const NodePoint& center, const std::vector<Neighbour>& nbrs,
                           const CropOptions& o, const CropTransform& t = {});

}  // namespace sam::edges
