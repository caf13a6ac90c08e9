// sam-read's edge stage: phi_edge at every scale + Sinkhorn, the multi-scale merge and the
// post-processing, on the nodes of the node stage or of --nodes-from.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "sam/graph/sam.hpp"

namespace sam::read {

struct EdgeStageOptions {
    std::string model;            // "" = the bundled model of --type
    std::string nodes_from;       // GraphML whose nodes replace the node stage (paper (B)/(C) protocol)
    double threshold = -1;        // < 0 = the model's
    std::vector<int> scales;      // indices of the scales to run; empty = all
    int batch = 32;
    // Post-processing (sam/edges/refine.hpp); < 0 / unset = the map type's default.
    double max_detour = -1;       // 0 = no free-space check
    int ink_threshold = -1;
    bool turn_check = false;
    bool keep_isolated = false;
    bool no_refine = false;       // none of them
};

// Binds --edge-model, --nodes-from, --edge-threshold, --edge-scales and the post-processing options.
void add_edge_options(CLI::App& app, EdgeStageOptions& o);

// The bundled model of a map type ("sketch" when empty) for a network ("node" or "edge"):
// <type>_<network>.pt in $SAM_MODEL_DIR, the installed model folder, or the source tree's
// models/. Throws sam::Error naming the places it looked.
std::string default_model(const std::string& map_type, const std::string& network);

// The nodes of a GraphML file, without its edges. Throws IoError / FormatError.
Sam read_nodes_from(const std::string& path);

// Predicts sam's edges on the map and post-processes them; records what it used under
// params["edges"]. Drops changepoints no edge reaches unless the nodes were given (--nodes-from)
// or --keep-isolated.
void run_edge_stage(const cv::Mat& image, Sam& sam, const EdgeStageOptions& o, const std::string& map_type,
                    nlohmann::json& params);

}  // namespace sam::read
