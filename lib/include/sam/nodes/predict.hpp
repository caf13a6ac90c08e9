// Node prediction (the paper's Algorithm 1): score a grid of points over the map with phi_node,
// keep scores above beta_cp, grow compact, roughly convex clusters of the survivors, keep the
// best point of each cluster, and add the user's destinations.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sam/graph/sam.hpp"
#include "sam/nodes/node_model.hpp"

namespace sam::nodes {

enum class ScoringMode {
    dense,      // one fully-convolutional pass over the padded map, bilinear onto the grid
    per_patch,  // one patch forward pass per grid point (the reference algorithm; slow)
    // Dense passes at every scaled pixel (refine = the network's stride), each grid point
    // looked up at its rounded scaled position as per_patch crops it: per_patch's scores, to
    // float rounding, at a fraction of its cost (the equivalence check for the dense path).
    dense_exact,
};

struct NodeOptions {
    double grid_step = 0;         // 0 = the model's
    double threshold = -1;        // < 0 = the model's
    double cluster_radius = -1;   // < 0 = the model's
    double min_convexity = -1;    // < 0 = the model's
    int min_cluster_size = 1;     // clusters with fewer grid points are dropped
    ScoringMode mode = ScoringMode::dense;
    int batch = 256;              // per_patch batch size
    int refine = 2;               // dense: shift-and-stitch passes per axis (lattice = stride / refine)
    int views = 0;                // dense: dihedral test-time views 1, 2, 4 or 8; 0 = the model's
};

// Scores of a regular grid: point (c, r) is at native pixel (c step, r step).
struct ScoreGrid {
    double step = 2.5;
    int cols = 0;
    int rows = 0;
    std::vector<float> scores;  // row-major, sigmoid probabilities
    float at(int c, int r) const { return scores[static_cast<std::size_t>(r) * cols + c]; }
};

struct ScoredPoint {
    double x = 0;
    double y = 0;
    double score = 0;
    int cluster_size = 0;
};

struct ClusterOptions {
    double threshold = 0.9;
    double radius = 12;
    double min_convexity = 0.6;
    int min_size = 1;
};

// Scores the grid over an 8-bit BGR map. Dense mode runs refine x refine shifted fully-
// convolutional passes (shift-and-stitch; each lattice value is exactly a patch pass) and
// interpolates the logits bilinearly onto the grid; with views > 1 it averages the logits of that
// many dihedral transforms of the map (1: as is; 2: + mirrored in x; 4: + mirrored in y and both;
// 8: + the four transposed), 0 = the model's. dense_exact and per_patch read one view. Throws
// std::invalid_argument on an empty image or a views count other than 0, 1, 2, 4, 8.
ScoreGrid score_grid(const cv::Mat& image, NodeModel& model, double grid_step, ScoringMode mode, int batch = 256,
                     int refine = 2, int views = 0);

// GrowCompactClusters-style: seeds in decreasing score order; a seed grows over 8-connected
// surviving grid points while each new point is within radius of the seed and the cluster's
// point area stays >= min_convexity of its convex hull. Returns the best (seed) point of each
// cluster, in decreasing score order. Deterministic (ties broken by grid index).
std::vector<ScoredPoint> grow_compact_clusters(const ScoreGrid& grid, const ClusterOptions& options);

// Score, threshold and cluster: the changepoints of a map. With grid_out, also hands back the
// score grid the clusters were grown on.
std::vector<ScoredPoint> predict_changepoints(const cv::Mat& image, NodeModel& model, const NodeOptions& options,
                                              ScoreGrid* grid_out = nullptr);

// The score grid as a picture the size of the map: the map washed out to grey, scores drawn
// over it with a perceptual colour map (transparent at 0, opaque yellow at 1), and the points
// at or above threshold outlined; for looking at what phi_node sees (sam-read --scores).
cv::Mat score_heatmap(const cv::Mat& image, const ScoreGrid& grid, double threshold);

// A SAM with the changepoints (score set, ids "c<i>") and then the destinations (ids "d<i>"),
// image size and map type filled in; no edges.
Sam make_node_sam(const std::vector<ScoredPoint>& changepoints, const std::vector<cv::Point2d>& destinations,
                  int image_width, int image_height, const std::string& map_type);

}  // namespace sam::nodes
