#include "sam/sim/world.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/synth/geojson.hpp"

namespace sam::sim {

namespace {

constexpr double margin_m = 1.0;  // wall band around the extent so rays always end
constexpr int fill_shift = 4;     // fillPoly sub-pixel bits: vertices at 1/16 cell

using Json = nlohmann::json;

Vec2 parse_point(const Json& p, const std::string& name) {
    if (!p.is_array() || p.size() < 2 || !p[0].is_number() || !p[1].is_number())
        throw FormatError(name, 0, "coordinate is not [x, y]");
    return {p[0].get<double>(), p[1].get<double>()};
}

Polygon parse_ring(const Json& ring, const std::string& name) {
    if (!ring.is_array() || ring.size() < 3) throw FormatError(name, 0, "polygon ring has fewer than 3 points");
    Polygon out;
    for (const auto& p : ring) out.push_back(parse_point(p, name));
    if (out.size() > 3 && out.front() == out.back()) out.pop_back();
    return out;
}

}  // namespace

SimWorld::SimWorld(const std::vector<Polygon>& free_polygons, double x0, double y0, double x1, double y1,
                   std::vector<std::vector<Vec2>> centre_lines, double resolution)
    : m_res(resolution), m_x0(x0), m_y0(y0), m_x1(x1), m_y1(y1), m_lines(std::move(centre_lines)) {
    if (!(x1 > x0) || !(y1 > y0) || !(resolution > 0)) throw Error("sim world: empty extent or bad resolution");
    m_gx0 = x0 - margin_m;
    m_gy0 = y0 - margin_m;
    const int cols = static_cast<int>(std::ceil((x1 - x0 + 2 * margin_m) / resolution));
    const int rows = static_cast<int>(std::ceil((y1 - y0 + 2 * margin_m) / resolution));
    m_occ = cv::Mat::zeros(rows, cols, CV_8U);
    const double scale = static_cast<double>(1 << fill_shift);
    for (const auto& poly : free_polygons) {
        if (poly.size() < 3) continue;
        std::vector<cv::Point> pts;
        pts.reserve(poly.size());
        // Pixel (c, r) of fillPoly is centred at integer (c, r): shift by half a cell so that a
        // cell is free when its centre lies inside the polygon.
        for (const auto& p : poly)
            pts.emplace_back(static_cast<int>(std::lround(((p.x() - m_gx0) / resolution - 0.5) * scale)),
                             static_cast<int>(std::lround(((p.y() - m_gy0) / resolution - 0.5) * scale)));
        const cv::Point* data = pts.data();
        const int n = static_cast<int>(pts.size());
        cv::fillPoly(m_occ, &data, &n, 1, cv::Scalar(255), cv::LINE_8, fill_shift);
    }
    cv::Mat dist;
    cv::distanceTransform(m_occ, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
    // distanceTransform measures centre to centre of the nearest wall cell; the wall's surface is
    // half a cell nearer.
    m_clear = cv::max((dist - 0.5f) * static_cast<float>(resolution), 0.0f);
    m_clear.setTo(0.0f, m_occ == 0);
}

SimWorld SimWorld::from_world(const synth::World& world, double resolution) {
    const std::string name = "world " + std::to_string(world.seed);
    return from_geojson({{name + " polygons", synth::world_to_geojson(world, synth::WorldLayer::polygons)},
                         {name + " lines", synth::world_to_geojson(world, synth::WorldLayer::lines)}},
                        resolution);
}

SimWorld SimWorld::from_geojson(const std::string& text, const std::string& name, double resolution) {
    return from_geojson({{name, text}}, resolution);
}

SimWorld SimWorld::from_geojson(const std::vector<GeoJsonText>& layers, double resolution) {
    if (layers.empty()) throw Error("sim: no GeoJSON layers");
    std::array<double, 4> ext{};
    std::vector<Polygon> polys;
    std::vector<std::vector<Vec2>> lines;
    for (std::size_t li = 0; li < layers.size(); ++li) {
        const std::string& name = layers[li].name;
        const std::string& text = layers[li].text;
        Json root;
        try {
            root = Json::parse(text);
        } catch (const Json::parse_error& e) {
            throw FormatError(name, 0, std::string("not JSON: ") + e.what());
        }
        if (!root.is_object() || root.value("type", "") != "FeatureCollection" || !root.contains("features") ||
            !root["features"].is_array())
            throw FormatError(name, 0, "not a GeoJSON FeatureCollection");
        if (!root.contains("sam_synth") || !root["sam_synth"].is_object())
            throw FormatError(name, 0, "no \"sam_synth\" member (not sam-synth geometry)");
        const Json& meta = root["sam_synth"];
        if (!meta.contains("extent") || !meta["extent"].is_array() || meta["extent"].size() != 4)
            throw FormatError(name, 0, "sam_synth.extent is not [x0, y0, x1, y1]");
        for (std::size_t i = 0; i < 4; ++i) {
            if (!meta["extent"][i].is_number()) throw FormatError(name, 0, "sam_synth.extent is not numeric");
            if (li == 0) ext[i] = meta["extent"][i].get<double>();
        }
        for (const auto& f : root["features"]) {
            if (!f.is_object() || !f.contains("properties") || !f.contains("geometry") || !f["geometry"].is_object())
                throw FormatError(name, 0, "feature without properties or geometry");
            const std::string feature = f["properties"].value("feature", "");
            const Json& g = f["geometry"];
            const std::string type = g.value("type", "");
            if (!g.contains("coordinates")) throw FormatError(name, 0, "feature '" + feature + "' has no coordinates");
            const Json& c = g["coordinates"];
            if (feature == "free_space" || feature == "room" || feature == "door") {
                if (type == "Polygon") {
                    if (!c.is_array() || c.empty()) throw FormatError(name, 0, "empty polygon in '" + feature + "'");
                    polys.push_back(parse_ring(c[0], name));
                } else if (type == "MultiPolygon") {
                    if (!c.is_array()) throw FormatError(name, 0, "bad MultiPolygon in '" + feature + "'");
                    for (const auto& poly : c) {
                        if (!poly.is_array() || poly.empty()) throw FormatError(name, 0, "empty polygon in '" + feature + "'");
                        polys.push_back(parse_ring(poly[0], name));
                    }
                } else {
                    throw FormatError(name, 0, "feature '" + feature + "' has geometry " + type + ", expected a polygon");
                }
            } else if ((feature == "corridor" || feature == "road") && type == "LineString") {
                std::vector<Vec2> line;
                for (const auto& p : c) line.push_back(parse_point(p, name));
                lines.push_back(std::move(line));
            }
        }
    }
    if (polys.empty()) {
        std::string names;
        for (const auto& l : layers) names += (names.empty() ? "" : ", ") + l.name;
        throw FormatError(names, 0, "no free_space / room / door polygons");
    }
    return SimWorld(polys, ext[0], ext[1], ext[2], ext[3], std::move(lines), resolution);
}

bool SimWorld::is_free(double x, double y) const {
    const int c = static_cast<int>(std::floor((x - m_gx0) / m_res));
    const int r = static_cast<int>(std::floor((y - m_gy0) / m_res));
    return cell_free(c, r);
}

double SimWorld::clearance(double x, double y) const {
    if (!is_free(x, y)) return 0.0;
    const double u = (x - m_gx0) / m_res - 0.5;
    const double v = (y - m_gy0) / m_res - 0.5;
    const int c = static_cast<int>(std::floor(u));
    const int r = static_cast<int>(std::floor(v));
    const double fu = u - c, fv = v - r;
    auto at = [&](int cc, int rr) -> double {
        if (cc < 0 || rr < 0 || cc >= m_clear.cols || rr >= m_clear.rows) return 0.0;
        return m_clear.at<float>(rr, cc);
    };
    return (1 - fv) * ((1 - fu) * at(c, r) + fu * at(c + 1, r)) + fv * ((1 - fu) * at(c, r + 1) + fu * at(c + 1, r + 1));
}

double SimWorld::raycast(double x, double y, double theta, double max_range) const {
    // Amanatides-Woo grid traversal in cell units.
    const double u = (x - m_gx0) / m_res, v = (y - m_gy0) / m_res;
    int c = static_cast<int>(std::floor(u)), r = static_cast<int>(std::floor(v));
    if (!cell_free(c, r)) return 0.0;
    const double dx = std::cos(theta), dy = std::sin(theta);
    const double inf = std::numeric_limits<double>::infinity();
    const int sc = dx > 0 ? 1 : -1, sr = dy > 0 ? 1 : -1;
    const double tdc = std::abs(dx) > 1e-12 ? 1.0 / std::abs(dx) : inf;
    const double tdr = std::abs(dy) > 1e-12 ? 1.0 / std::abs(dy) : inf;
    double tc = std::abs(dx) > 1e-12 ? ((dx > 0 ? (c + 1 - u) : (u - c)) * tdc) : inf;
    double tr = std::abs(dy) > 1e-12 ? ((dy > 0 ? (r + 1 - v) : (v - r)) * tdr) : inf;
    const double tmax = max_range / m_res;
    while (true) {
        double t;
        if (tc < tr) {
            t = tc;
            tc += tdc;
            c += sc;
        } else {
            t = tr;
            tr += tdr;
            r += sr;
        }
        if (t >= tmax) return max_range;
        if (!cell_free(c, r)) return t * m_res;
    }
}

bool SimWorld::line_of_sight(const Vec2& a, const Vec2& b) const {
    const double len = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / (0.5 * m_res))));
    for (int i = 0; i <= n; ++i) {
        const Vec2 p = a + (b - a) * (static_cast<double>(i) / n);
        if (!is_free(p.x(), p.y())) return false;
    }
    return true;
}

bool operator==(const SimWorld& a, const SimWorld& b) {
    if (a.m_res != b.m_res || a.m_x0 != b.m_x0 || a.m_y0 != b.m_y0 || a.m_x1 != b.m_x1 || a.m_y1 != b.m_y1)
        return false;
    if (a.m_occ.size() != b.m_occ.size() || a.m_lines != b.m_lines) return false;
    return cv::countNonZero(a.m_occ != b.m_occ) == 0 && cv::countNonZero(a.m_clear != b.m_clear) == 0;
}

SimWorld load_sim_world(const std::string& path, double resolution) {
    if (path == "-") return SimWorld::from_geojson(io::read_all(path), io::display_name(path), resolution);
    // The geometry's name: path less a layer's ending.
    std::string base = path;
    for (const synth::WorldLayer l : synth::world_layers) {
        const std::string end = std::string(".") + synth::to_string(l) + ".geojson";
        if (base.size() > end.size() && base.compare(base.size() - end.size(), end.size(), end) == 0) {
            base.resize(base.size() - end.size());
            break;
        }
    }
    std::vector<SimWorld::GeoJsonText> layers;
    for (const synth::WorldLayer l : {synth::WorldLayer::polygons, synth::WorldLayer::lines}) {
        const std::string p = synth::world_layer_path(base, l);
        layers.push_back({io::display_name(p), io::read_all(p)});
    }
    return SimWorld::from_geojson(layers, resolution);
}

}  // namespace sam::sim
