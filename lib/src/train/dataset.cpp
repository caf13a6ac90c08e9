#include "sam/train/dataset.hpp"

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"
#include "sam/io/reference_json.hpp"

namespace fs = std::filesystem;

namespace sam::train {

namespace {
bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string resolve(const fs::path& base, const std::string& p) {
    fs::path q(p);
    return (q.is_absolute() ? q : base / q).string();
}
}  // namespace

TrainingMap load_map(const std::string& image_path, const std::string& graph_path) {
    TrainingMap m;
    m.source = graph_path;
    m.image = io::read_image(image_path);
    std::string stem = fs::path(image_path).stem().string();
    m.name = stem;
    Sam sam;
    if (ends_with(graph_path, ".json")) {
        io::ReferenceImportOptions o;
        o.image_width = m.image.cols;
        o.image_height = m.image.rows;
        o.image = fs::path(image_path).filename().string();
        sam = io::read_reference_json(graph_path, o);
    } else {
        sam = io::read_graphml(graph_path);
    }
    for (NodeId v : sam.nodes()) {
        const auto& n = sam.node(v);
        (n.kind == NodeKind::changepoint ? m.changepoints : m.destinations).emplace_back(n.x, n.y);
    }
    for (EdgeId e : sam.edges()) {
        const auto& a = sam.node(sam.source(e));
        const auto& b = sam.node(sam.target(e));
        m.routes.emplace_back(cv::Point2d(a.x, a.y), cv::Point2d(b.x, b.y));
    }
    return m;
}

std::vector<TrainingMap> load_maps(const std::vector<std::string>& sources) {
    std::vector<TrainingMap> maps;
    for (const auto& source : sources)
        for (auto& m : load_maps(source)) maps.push_back(std::move(m));
    return maps;
}

std::vector<TrainingMap> load_maps(const std::string& source) {
    std::vector<TrainingMap> out;
    const fs::path path(source);
    if (fs::is_directory(path)) {
        std::vector<std::pair<std::string, std::string>> pairs;
        for (const auto& entry : fs::directory_iterator(path)) {
            const std::string f = entry.path().filename().string();
            std::string stem;
            if (ends_with(f, "_graph.json")) stem = f.substr(0, f.size() - 11);
            else if (ends_with(f, ".graphml")) stem = f.substr(0, f.size() - 8);
            else continue;
            for (const char* ext : {".jpeg", ".jpg", ".png"}) {
                if (fs::exists(path / (stem + ext))) {
                    pairs.emplace_back((path / (stem + ext)).string(), entry.path().string());
                    break;
                }
            }
        }
        std::sort(pairs.begin(), pairs.end());
        for (const auto& [img, graph] : pairs) out.push_back(load_map(img, graph));
        if (out.empty()) throw IoError(source + ": no annotated maps (NAME_graph.json or NAME.graphml with an image)");
        return out;
    }
    const std::string text = io::read_all(source);
    const fs::path base = path.parent_path();
    if (ends_with(source, ".json")) {
        nlohmann::json j;
        try {
            j = nlohmann::json::parse(text);
        } catch (const nlohmann::json::exception& e) {
            throw FormatError(source, 0, std::string("manifest is not JSON: ") + e.what());
        }
        const nlohmann::json& list = j.is_object() && j.contains("maps") ? j["maps"] : j;
        if (!list.is_array()) throw FormatError(source, 0, "manifest must be an array of {image, graph}");
        for (const auto& e : list) {
            if (!e.is_object()) throw FormatError(source, 0, "manifest entry is not an object");
            std::string img = e.value("image", std::string());
            std::string graph = e.value("graph", e.value("graphml", std::string()));
            if (img.empty() || graph.empty()) throw FormatError(source, 0, "manifest entry lacks image or graph");
            out.push_back(load_map(resolve(base, img), resolve(base, graph)));
        }
    } else {
        std::istringstream in(text);
        std::string line;
        long number = 0;
        while (std::getline(in, line)) {
            ++number;
            if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
            while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
            if (line.empty()) continue;
            const auto comma = line.find(',');
            if (comma == std::string::npos) throw FormatError(source, number, "expected 'image,graph'");
            std::string img = line.substr(0, comma), graph = line.substr(comma + 1);
            if (auto c2 = graph.find(','); c2 != std::string::npos) graph.resize(c2);
            if (number == 1 && img.find("image") != std::string::npos) continue;  // header
            out.push_back(load_map(resolve(base, img), resolve(base, graph)));
        }
    }
    if (out.empty()) throw FormatError(source, 0, "manifest lists no maps");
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
