// sam-read's edge stage: phi_edge at every scale + Sinkhorn, the multi-scale merge and the
// post-processing, on the nodes of the node stage or of --nodes-from.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "sam/edges/phi_edge.hpp"
#include "sam/graph/sam.hpp"
#include "sam/nodes/node_model.hpp"
#include "sam/roads/road_model.hpp"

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
    bool no_corridors = false;
    bool no_refine = false;       // none of them
};

// Binds --edge-model, --nodes-from, --edge-threshold, --edge-scales and the post-processing options.
void add_edge_options(CLI::App& app, EdgeStageOptions& o);

// The bundled model of a map type ("sketch" when empty) for a network ("node" or "edge"):
// <type>_<network>.pt, found by io::find_model_file ($SAM_MODEL_DIR, the installed model folder
// beside the running binary, the source tree's models/ from the build tree), logged at -v.
// Throws IoError naming the places it looked.
std::string default_model(const std::string& map_type, const std::string& network);

// The nodes of a GraphML file, without its edges. Throws IoError / FormatError.
Sam read_nodes_from(const std::string& path);

// The networks a run has loaded, by file: a batch loads each once, whatever the number of maps
// (and whichever of its threads asks first).
class ModelCache {
public:
    nodes::NodeModel& node(const std::string& path);
    edges::LoadedEdgeModel& edge(const std::string& path);
    roads::RoadModel& road(const std::string& path);

private:
    std::mutex m_lock;
    std::map<std::string, std::unique_ptr<nodes::NodeModel>> m_node;
    std::map<std::string, std::unique_ptr<edges::LoadedEdgeModel>> m_edge;
    std::map<std::string, std::unique_ptr<roads::RoadModel>> m_road;
};

// Predicts sam's edges on the map and post-processes them; records what it used under
// params["edges"]. Drops changepoints no edge reaches unless the nodes were given (--nodes-from)
// or --keep-isolated.
void run_edge_stage(const cv::Mat& image, Sam& sam, const EdgeStageOptions& o, const std::string& map_type,
                    nlohmann::json& params, ModelCache& models);

}  // namespace sam::read
