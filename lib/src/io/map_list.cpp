#include "sam/io/map_list.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"
#include "sam/io/reference_json.hpp"

namespace sam::io {

namespace {
namespace fs = std::filesystem;

bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

double parse_scale(const std::string& text, const std::string& source, long line) {
    errno = 0;
    char* end = nullptr;
    const double f = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || errno != 0 || !std::isfinite(f) || f <= 0)
        throw FormatError(source, line, "scale '" + text + "' is not a positive number");
    return f;
}

std::vector<MapEntry> list_folder(const fs::path& folder) {
    std::vector<MapEntry> out;
    for (const auto& entry : fs::directory_iterator(folder)) {
        const std::string f = entry.path().filename().string();
        std::string stem;
        if (ends_with(f, "_graph.json")) stem = f.substr(0, f.size() - 11);
        else if (ends_with(f, ".graphml")) stem = f.substr(0, f.size() - 8);
        else continue;
        for (const char* ext : {".jpeg", ".jpg", ".png"}) {
            if (fs::exists(folder / (stem + ext))) {
                out.push_back({(folder / (stem + ext)).string(), entry.path().string(), {}, 1.0});
                break;
            }
        }
    }
    std::sort(out.begin(), out.end(), [](const MapEntry& a, const MapEntry& b) {
        return std::tie(a.image, a.graph) < std::tie(b.image, b.graph);
    });
    if (out.empty())
        throw IoError(folder.string() + ": no annotated maps (NAME_graph.json or NAME.graphml beside an image)");
    return out;
}

std::vector<MapEntry> list_json(const std::string& text, const std::string& source, const std::string& base) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        throw FormatError(source, 0, std::string("manifest is not JSON: ") + e.what());
    }
    const nlohmann::json& list = j.is_object() && j.contains("maps") ? j["maps"] : j;
    if (!list.is_array()) throw FormatError(source, 0, "manifest must be an array of {image, graph}");
    std::vector<MapEntry> out;
    for (const auto& e : list) {
        const std::string at = "map " + std::to_string(out.size() + 1);
        if (!e.is_object()) throw FormatError(source, 0, at + ": not an object");
        auto text_field = [&](const char* key) {
            if (!e.contains(key)) return std::string();
            if (!e[key].is_string()) throw FormatError(source, 0, at + ": \"" + key + "\" is not a string");
            return e[key].get<std::string>();
        };
        MapEntry m;
        m.image = text_field("image");
        m.graph = e.contains("graph") ? text_field("graph") : text_field("graphml");
        m.type = text_field("type");
        if (m.image.empty() || m.graph.empty()) throw FormatError(source, 0, at + ": no \"image\" or \"graph\"");
        if (e.contains("scale")) {
            const auto& s = e["scale"];
            if (!s.is_number() || !std::isfinite(s.get<double>()) || s.get<double>() <= 0)
                throw FormatError(source, 0, at + ": \"scale\" is not a positive number");
            m.scale = s.get<double>();
        }
        m.image = manifest_path(base, m.image);
        m.graph = manifest_path(base, m.graph);
        out.push_back(std::move(m));
    }
    return out;
}

std::vector<MapEntry> list_csv(const std::string& text, const std::string& source, const std::string& base) {
    const auto rows = csv_rows(text);
    // Column indices; without a header, image and graph are the first two.
    int c_image = 0, c_graph = 1, c_scale = -1, c_type = -1;
    std::size_t first = 0;
    if (!rows.empty() && std::find(rows[0].fields.begin(), rows[0].fields.end(), "image") != rows[0].fields.end()) {
        const auto c = csv_columns(rows[0].fields, {"image", "graph", "graphml", "scale", "type"});
        c_image = c[0];
        c_graph = c[1] < 0 ? c[2] : c[2] < 0 ? c[1] : std::min(c[1], c[2]);  // whichever comes first
        c_scale = c[3];
        c_type = c[4];
        if (c_graph < 0) throw FormatError(source, rows[0].line, "the header names no 'graph' or 'graphml' column");
        first = 1;
    }
    std::vector<MapEntry> out;
    for (std::size_t r = first; r < rows.size(); ++r) {
        const auto& fields = rows[r].fields;
        auto field = [&](int c) { return c >= 0 && c < static_cast<int>(fields.size()) ? fields[c] : std::string(); };
        MapEntry m;
        m.image = field(c_image);
        m.graph = field(c_graph);
        if (m.image.empty() || m.graph.empty()) throw FormatError(source, rows[r].line, "expected 'image,graph'");
        m.type = field(c_type);
        if (c_scale >= 0) m.scale = parse_scale(field(c_scale), source, rows[r].line);
        m.image = manifest_path(base, m.image);
        m.graph = manifest_path(base, m.graph);
        out.push_back(std::move(m));
    }
    return out;
}
}  // namespace

std::vector<std::string> csv_fields(const std::string& line) {
    std::vector<std::string> out;
    std::string field;
    std::istringstream in(line);
    auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
    while (std::getline(in, field, ',')) {
        while (!field.empty() && blank(field.front())) field.erase(field.begin());
        while (!field.empty() && blank(field.back())) field.pop_back();
        out.push_back(field);
    }
    if (!line.empty() && line.back() == ',') out.emplace_back();
    return out;
}

std::vector<CsvRow> csv_rows(const std::string& text) {
    std::vector<CsvRow> out;
    std::istringstream in(text);
    std::string line;
    long number = 0;
    while (std::getline(in, line)) {
        ++number;
        if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
        while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
        if (line.empty()) continue;
        out.push_back({number, csv_fields(line)});
    }
    return out;
}

std::vector<int> csv_columns(const std::vector<std::string>& header, const std::vector<std::string>& names) {
    std::vector<int> out;
    for (const auto& n : names) {
        const auto at = std::find(header.begin(), header.end(), n);
        out.push_back(at == header.end() ? -1 : static_cast<int>(at - header.begin()));
    }
    return out;
}

std::string manifest_path(const std::string& base, const std::string& path) {
    if (path.empty() || base.empty() || fs::path(path).is_absolute()) return path;
    return (fs::path(base) / path).string();
}

std::vector<MapEntry> list_maps(const std::string& source) {
    const fs::path path(source);
    if (fs::is_directory(path)) return list_folder(path);
    const std::string text = read_all(source);
    const std::string base = path.parent_path().string();
    auto out = ends_with(source, ".json") ? list_json(text, source, base) : list_csv(text, source, base);
    if (out.empty()) throw FormatError(source, 0, "manifest lists no maps");
    return out;
}

cv::Point2d to_scaled(cv::Point2d p, double f) { return {(p.x + 0.5) * f - 0.5, (p.y + 0.5) * f - 0.5}; }
cv::Point2d from_scaled(cv::Point2d p, double f) { return {(p.x + 0.5) / f - 0.5, (p.y + 0.5) / f - 0.5}; }

cv::Mat resample(const cv::Mat& image, double f) {
    if (f == 1.0) return image;
    const cv::Size size(static_cast<int>(std::lround(image.cols * f)), static_cast<int>(std::lround(image.rows * f)));
    cv::Mat out;
    cv::resize(image, out, size, 0, 0, f < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
    return out;
}

void scale_positions(Sam& sam, double f, cv::Size image_size) {
    for (auto v : sam.nodes()) {
        const cv::Point2d p = to_scaled({sam.node(v).x, sam.node(v).y}, f);
        sam.node(v).x = p.x;
        sam.node(v).y = p.y;
    }
    sam.props().image_width = image_size.width;
    sam.props().image_height = image_size.height;
}

AnnotatedMap load_map(const MapEntry& entry, const std::string& type) {
    AnnotatedMap m;
    m.source = entry.graph;
    m.name = fs::path(entry.image).stem().string();
    const cv::Mat image = read_image(entry.image);
    if (ends_with(entry.graph, ".json")) {
        ReferenceImportOptions o;
        o.image_width = image.cols;
        o.image_height = image.rows;
        o.image = fs::path(entry.image).filename().string();
        o.map_type = entry.type.empty() ? type : entry.type;
        m.sam = read_reference_json(entry.graph, o);
    } else {
        m.sam = read_graphml(entry.graph);
    }
    m.image = resample(image, entry.scale);
    if (m.image.cols < 1 || m.image.rows < 1)
        throw FormatError(entry.image, 0, "nothing left of the map at scale " + std::to_string(entry.scale));
    if (entry.scale != 1.0) scale_positions(m.sam, entry.scale, m.image.size());
    return m;
}

}  // namespace sam::io
