// Training maps: a map image with its annotated changepoints and destinations, from the
// reference layout (NAME_graph.json beside NAME.jpeg/.png) or a manifest of image/GraphML pairs.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace sam::train {

struct TrainingMap {
    std::string name;    // file stem, for cards and logs
    std::string source;  // where it was read from
    cv::Mat image;       // 8-bit BGR
    std::vector<cv::Point2d> changepoints;
    std::vector<cv::Point2d> destinations;
    // The annotated edges as segments (start, end), one per edge: the routes a robot takes,
    // where the sampler draws negatives that look like changepoints' surroundings.
    std::vector<std::pair<cv::Point2d, cv::Point2d>> routes;
};

// The maps `source` names (a folder or a manifest: io::list_maps), each resampled by its
// manifest scale. Throws IoError / FormatError.
std::vector<TrainingMap> load_maps(const std::string& source);
// The maps of several sources, in order.
std::vector<TrainingMap> load_maps(const std::vector<std::string>& sources);

// One map from an image and a graph file.
TrainingMap load_map(const std::string& image_path, const std::string& graph_path);

// Keeps (keep = true) or drops the maps whose name is in names. Throws UsageError when a name
// matches no map.
std::vector<TrainingMap> select_maps(std::vector<TrainingMap> maps, const std::vector<std::string>& names, bool keep);

}  // namespace sam::train
