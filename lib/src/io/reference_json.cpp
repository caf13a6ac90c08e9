#include "sam/io/reference_json.hpp"

#include <cmath>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "sam/error.hpp"
#include "sam/io/file.hpp"

namespace sam::io {

using nlohmann::json;

Sam parse_reference_json(const std::string& text, const ReferenceImportOptions& options, const std::string& name) {
    if (options.image_height <= 0)
        throw UsageError(name + ": the image height is needed to flip the reference y axis (give the map image)");
    json j;
    try {
        j = json::parse(text);
    } catch (const json::parse_error& e) {
        // nlohmann reports a byte offset; turn it into a line for the message.
        long line = 1;
        for (std::size_t i = 0; i < text.size() && i < e.byte; ++i) line += text[i] == '\n';
        std::string what = e.what();
        const auto pos = what.find("parse error");
        throw FormatError(name, text.empty() ? 0 : line, "malformed JSON: " + (pos == std::string::npos ? what : what.substr(pos)));
    } catch (const json::out_of_range& e) {  // a number too large for a double (1e999)
        const std::string what = e.what();  // "[json.exception.out_of_range.406] number overflow parsing '1e999'"
        const auto pos = what.find("] ");
        throw FormatError(name, 0, "malformed JSON: " + (pos == std::string::npos ? what : what.substr(pos + 2)));
    }
    if (!j.is_object()) throw FormatError(name, 0, "top level is not a JSON object");
    for (const char* k : {"graph_node_pos", "graph_node_labels", "graph_edges"})
        if (!j.contains(k) || !j[k].is_array()) throw FormatError(name, 0, std::string("missing or non-array field '") + k + "'");
    const auto& pos = j["graph_node_pos"];
    const auto& labels = j["graph_node_labels"];
    const auto& edges = j["graph_edges"];
    if (pos.size() != labels.size())
        throw FormatError(name, 0, "graph_node_pos has " + std::to_string(pos.size()) + " entries but graph_node_labels has " +
                                       std::to_string(labels.size()));

    Sam sam;
    auto& gp = sam.props();
    gp.image = options.image;
    gp.image_width = options.image_width;
    gp.image_height = options.image_height;
    gp.map_type = options.map_type;
    gp.provenance.tool = "sam-annotate import";
    const double H = options.image_height;
    for (std::size_t i = 0; i < pos.size(); ++i) {
        const auto& p = pos[i];
        const std::string field = "graph_node_pos[" + std::to_string(i) + "]";
        if (!p.is_array() || p.size() < 2 || !p[0].is_number() || !p[1].is_number())
            throw FormatError(name, 0, field + " is not an array starting with two numbers");
        const double px = p[0].get<double>(), py = p[1].get<double>();
        if (!std::isfinite(px) || !std::isfinite(py)) throw FormatError(name, 0, field + " is not finite");
        if (!labels[i].is_boolean() && !labels[i].is_number_integer())
            throw FormatError(name, 0, "graph_node_labels[" + std::to_string(i) + "] is not a boolean");
        const bool dest = labels[i].is_boolean() ? labels[i].get<bool>() : labels[i].get<int>() != 0;
        sam.add_node(dest ? NodeKind::destination : NodeKind::changepoint, px, H - 1.0 - py, "n" + std::to_string(i));
    }
    const auto& set = sam.behaviours();
    for (std::size_t i = 0; i < edges.size(); ++i) {
        const auto& e = edges[i];
        const std::string field = "graph_edges[" + std::to_string(i) + "]";
        if (!e.is_array() || e.size() < 3) throw FormatError(name, 0, field + " is not [src, dst, behaviour, slot]");
        for (std::size_t k = 0; k < e.size() && k < 4; ++k)
            if (!e[k].is_number_integer()) throw FormatError(name, 0, field + "[" + std::to_string(k) + "] is not an integer");
        const long s = e[0].get<long>(), t = e[1].get<long>(), b = e[2].get<long>();
        const long d = e.size() > 3 ? e[3].get<long>() : 0;
        const long n = static_cast<long>(pos.size());
        if (s < 0 || s >= n) throw FormatError(name, 0, field + ": source " + std::to_string(s) + " is not a node id (0.." + std::to_string(n - 1) + ")");
        if (t < 0 || t >= n) throw FormatError(name, 0, field + ": target " + std::to_string(t) + " is not a node id (0.." + std::to_string(n - 1) + ")");
        // Range-checked as long, before the narrowing casts below (2^32 + 1 must not become 1).
        if (b < 0 || b >= static_cast<long>(set.size()))
            throw FormatError(name, 0, field + ": behaviour " + std::to_string(b) + " is outside 0.." + std::to_string(set.size() - 1));
        if (d < 0) throw FormatError(name, 0, field + ": negative heading slot");
        if (d > std::numeric_limits<int>::max()) throw FormatError(name, 0, field + ": heading slot " + std::to_string(d) + " is too large");
        sam.add_edge(static_cast<NodeId>(s), static_cast<NodeId>(t), static_cast<int>(b), static_cast<int>(d), "e" + std::to_string(i));
    }
    return sam;
}

Sam read_reference_json(const std::string& path, const ReferenceImportOptions& options) {
    return parse_reference_json(read_all(path), options, display_name(path));
}

std::string to_reference_json(const Sam& sam, const std::string& scene_name) {
    const auto& gp = sam.props();
    if (gp.image_height <= 0) throw Error("reference export needs the image height (graph attribute image_height)");
    const double H = gp.image_height;
    json j;
    j["scene_name"] = scene_name.empty() ? std::filesystem::path(gp.image).stem().string() : scene_name;
    j["scene_dir"] = gp.image;
    json pos = json::array(), labels = json::array(), edges = json::array();
    std::vector<long> index(sam.num_nodes());
    long i = 0;
    for (auto v : sam.nodes()) {
        const auto& n = sam.node(v);
        if (!std::isfinite(n.x) || !std::isfinite(n.y)) throw Error("node '" + n.id + "' has no finite position: the reference format cannot hold it");
        const double px = n.x, py = H - 1.0 - n.y;
        pos.push_back({px, py, 0.1 * px, 0.5, 0.1 * py - 0.1 * H});
        labels.push_back(n.kind == NodeKind::destination);
        index[v] = i++;
    }
    for (auto e : sam.edges()) {
        const auto& ep = sam.edge(e);
        edges.push_back({index[sam.source(e)], index[sam.target(e)], ep.behaviour, ep.slot});
    }
    j["graph_node_pos"] = pos;
    j["graph_node_labels"] = labels;
    j["graph_edges"] = edges;
    return j.dump() + "\n";
}

}  // namespace sam::io
