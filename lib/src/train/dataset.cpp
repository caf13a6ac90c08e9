#include "sam/train/dataset.hpp"

#include <algorithm>
#include <set>

#include <nlohmann/json.hpp>

#include "sam/error.hpp"
#include "sam/io/map_list.hpp"

namespace sam::train {

namespace {
TrainingMap from_annotated(io::AnnotatedMap a) {
    TrainingMap m;
    m.name = std::move(a.name);
    m.source = std::move(a.source);
    m.image = std::move(a.image);
    const Sam& sam = a.sam;
    for (NodeId v : sam.nodes()) {
        const auto& n = sam.node(v);
        (n.kind == NodeKind::changepoint ? m.changepoints : m.destinations).emplace_back(n.x, n.y);
    }
    for (EdgeId e : sam.edges()) {
        const auto& s = sam.node(sam.source(e));
        const auto& t = sam.node(sam.target(e));
        m.routes.emplace_back(cv::Point2d(s.x, s.y), cv::Point2d(t.x, t.y));
    }
    return m;
}
}  // namespace

TrainingMap load_map(const std::string& image_path, const std::string& graph_path) {
    return from_annotated(io::load_map({image_path, graph_path, {}, 1.0}));
}

std::vector<TrainingMap> load_maps(const std::vector<std::string>& sources) {
    std::vector<TrainingMap> maps;
    for (const auto& source : sources)
        for (auto& m : load_maps(source)) maps.push_back(std::move(m));
    return maps;
}

std::vector<TrainingMap> load_maps(const std::string& source) {
    std::vector<TrainingMap> out;
    for (const auto& entry : io::list_maps(source)) out.push_back(from_annotated(io::load_map(entry)));
    return out;
}

std::vector<TrainingMap> select_maps(std::vector<TrainingMap> maps, const std::vector<std::string>& names, bool keep) {
    std::set<std::string> wanted(names.begin(), names.end());
    for (const auto& n : wanted)
        if (std::none_of(maps.begin(), maps.end(), [&](const TrainingMap& m) { return m.name == n; }))
            throw UsageError("no map named '" + n + "'");
    std::vector<TrainingMap> out;
    for (auto& m : maps)
        if (wanted.count(m.name) == (keep ? 1u : 0u)) out.push_back(std::move(m));
    return out;
}

}  // namespace sam::train
