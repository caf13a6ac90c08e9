// Georeferenced SAM -> GeoJSON (EPSG:4326) and osmnx-flavoured GraphML.
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sam/error.hpp"
#include "sam/io/geojson.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/xml.hpp"
#include "sam/osm/osm.hpp"

namespace sam::osm {
namespace {

// CRS coordinates of a node: geo_x/geo_y (+ the frame's node offset, see georeference_of)
// when present, else from the geotransform.
void geo_of(const Sam& sam, const GeoFrame& frame, const std::array<double, 2>& offset, NodeId v, double& x,
            double& y) {
    const auto& n = sam.node(v);
    if (n.geo_x && n.geo_y) {
        x = *n.geo_x + offset[0];
        y = *n.geo_y + offset[1];
    } else {
        frame.pixel_to_crs(n.x, n.y, x, y);
    }
}

using J = nlohmann::ordered_json;

// An extra attribute (kept as text in the SAM) as the JSON value it spells: true/false as
// booleans, JSON-syntax numbers as numbers ("007", "1e", "nan" stay strings), else the text.
J typed(const std::string& text) {
    if (text == "true") return true;
    if (text == "false") return false;
    std::size_t i = 0;
    const std::size_t n = text.size();
    auto digits = [&] {
        const std::size_t b = i;
        while (i < n && text[i] >= '0' && text[i] <= '9') ++i;
        return i > b;
    };
    if (i < n && text[i] == '-') ++i;
    if (i < n && text[i] == '0')
        ++i;
    else if (!digits())
        return text;
    if (i < n && text[i] == '.' && (++i, !digits())) return text;
    if (i < n && (text[i] == 'e' || text[i] == 'E')) {
        ++i;
        if (i < n && (text[i] == '+' || text[i] == '-')) ++i;
        if (!digits()) return text;
    }
    if (i != n) return text;
    const J v = J::parse(text, nullptr, false);
    if (v.is_discarded() || (v.is_number_float() && !std::isfinite(v.get<double>()))) return text;
    return v;
}

// Node lon/lat (RFC 7946 order).
std::vector<std::pair<double, double>> lonlat_of(const Sam& sam, const GeoFrame& frame,
                                                 const std::array<double, 2>& offset) {
    std::vector<std::pair<double, double>> ll(sam.num_nodes());
    for (NodeId v : sam.nodes()) {
        double x = 0, y = 0;
        geo_of(sam, frame, offset, v, x, y);
        if (!frame.crs_to_lonlat(x, y, ll[v].first, ll[v].second))
            throw Error("node " + sam.node(v).id + ": cannot transform its position to longitude/latitude");
    }
    return ll;
}

}  // namespace

const char* to_string(GeoLayer layer) {
    return layer == GeoLayer::nodes ? "nodes" : "edges";
}

std::string geojson_layer_path(const std::string& path, GeoLayer layer) {
    return io::geojson_layer_path(path, to_string(layer));
}

std::string to_geojson(const Sam& sam, GeoLayer layer) {
    std::array<double, 2> offset{};
    const GeoFrame frame(georeference_of(sam, &offset));
    const auto ll = lonlat_of(sam, frame, offset);
    J features = J::array();
    if (layer == GeoLayer::nodes) {
        for (NodeId v : sam.nodes()) {
            const auto& n = sam.node(v);
            J props = {{"id", n.id}, {"kind", to_string(n.kind)}, {"x", n.x}, {"y", n.y}};
            if (n.score) props["score"] = *n.score;
            for (const auto& [k, val] : n.extra)
                if (!props.contains(k)) props[k] = typed(val);
            features.push_back({{"type", "Feature"},
                                {"geometry", {{"type", "Point"}, {"coordinates", {ll[v].first, ll[v].second}}}},
                                {"properties", props}});
        }
    } else {
        for (EdgeId e : sam.edges()) {
            const auto& ep = sam.edge(e);
            const NodeId s = sam.source(e), t = sam.target(e);
            J props = {{"id", ep.id},
                       {"source", sam.node(s).id},
                       {"target", sam.node(t).id},
                       {"behaviour", sam.behaviours().contains(ep.behaviour) ? sam.behaviours().name(ep.behaviour)
                                                                             : std::to_string(ep.behaviour)},
                       {"slot", ep.slot}};
            if (ep.score) props["score"] = *ep.score;
            if (ep.scale) props["scale"] = *ep.scale;
            for (const auto& [k, val] : ep.extra)
                if (!props.contains(k)) props[k] = typed(val);
            features.push_back({{"type", "Feature"},
                                {"geometry",
                                 {{"type", "LineString"},
                                  {"coordinates", {{ll[s].first, ll[s].second}, {ll[t].first, ll[t].second}}}}},
                                {"properties", props}});
        }
    }
    J doc = {{"type", "FeatureCollection"}, {"features", features}};
    return doc.dump(1) + "\n";
}

std::string to_osmnx_graphml(const Sam& sam) {
    std::array<double, 2> offset{};
    const GeoReference ref = georeference_of(sam, &offset);
    const GeoFrame frame(ref);
    std::ostringstream o;
    o << "<?xml version='1.0' encoding='utf-8'?>\n"
         "<graphml xmlns=\"http://graphml.graphdrawing.org/xmlns\" "
         "xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:schemaLocation=\"http://graphml.graphdrawing.org/xmlns "
         "http://graphml.graphdrawing.org/xmlns/1.0/graphml.xsd\">\n";
    // osmnx writes every attribute as a string and converts known ones on load.
    const char* graph_keys[] = {
        "crs",           "created_with", "sam_image", "sam_image_width", "sam_image_height", "sam_geotransform",
        "sam_behaviours"};
    const char* node_keys[] = {"y", "x", "osmid", "street_count", "sam_id", "sam_kind", "sam_px", "sam_py"};
    const char* edge_keys[] = {"osmid", "length", "oneway", "sam_id", "sam_behaviour", "sam_slot"};
    for (const char* k : graph_keys)
        o << "  <key id=\"" << k << "\" for=\"graph\" attr.name=\"" << k << "\" attr.type=\"string\" />\n";
    for (const char* k : node_keys)
        o << "  <key id=\"" << k << "\" for=\"node\" attr.name=\"" << k << "\" attr.type=\"string\" />\n";
    for (const char* k : edge_keys)
        o << "  <key id=\"e_" << k << "\" for=\"edge\" attr.name=\"" << k << "\" attr.type=\"string\" />\n";
    o << "  <graph edgedefault=\"directed\">\n";
    const auto& gp = sam.props();
    auto gdata = [&](const char* k, const std::string& v) {
        o << "    <data key=\"" << k << "\">" << io::xml_escape(v) << "</data>\n";
    };
    gdata("crs", ref.crs);
    gdata("created_with", "sam-annotate");
    gdata("sam_image", gp.image);
    gdata("sam_image_width", std::to_string(gp.image_width));
    gdata("sam_image_height", std::to_string(gp.image_height));
    std::string gt;
    for (double d : ref.geotransform) gt += (gt.empty() ? "" : " ") + io::format_double(d);
    gdata("sam_geotransform", gt);
    gdata("sam_behaviours", sam.behaviours().to_spec());
    const auto& g = sam.graph();
    for (NodeId v : sam.nodes()) {
        const auto& n = sam.node(v);
        double x = 0, y = 0;
        geo_of(sam, frame, offset, v, x, y);
        std::set<NodeId> nb;
        for (auto [e, end] = boost::out_edges(v, g); e != end; ++e) nb.insert(boost::target(*e, g));
        for (auto [e, end] = boost::in_edges(v, g); e != end; ++e) nb.insert(boost::source(*e, g));
        o << "    <node id=\"" << v << "\">\n";
        auto nd = [&](const char* k, const std::string& val) {
            o << "      <data key=\"" << k << "\">" << io::xml_escape(val) << "</data>\n";
        };
        nd("y", io::format_double(y));
        nd("x", io::format_double(x));
        nd("osmid", std::to_string(v));
        nd("street_count", std::to_string(nb.size()));
        nd("sam_id", n.id);
        nd("sam_kind", to_string(n.kind));
        nd("sam_px", io::format_double(n.x));
        nd("sam_py", io::format_double(n.y));
        o << "    </node>\n";
    }
    std::map<std::pair<NodeId, NodeId>, int> keys;
    for (EdgeId e : sam.edges()) {
        const auto& ep = sam.edge(e);
        const NodeId s = sam.source(e), t = sam.target(e);
        const int key = keys[{s, t}]++;
        double sx = 0, sy = 0, tx = 0, ty = 0;
        std::string length;
        if (auto it = ep.extra.find("length"); it != ep.extra.end())
            length = it->second;
        else {
            // Great-circle-free fallback: distance in a local metric frame.
            double a = 0, b = 0, c = 0, d = 0, lon = 0, lat = 0;
            geo_of(sam, frame, offset, s, sx, sy);
            geo_of(sam, frame, offset, t, tx, ty);
            if (frame.crs_to_lonlat(sx, sy, lon, lat)) frame.lonlat_to_metric(lon, lat, a, b);
            if (frame.crs_to_lonlat(tx, ty, lon, lat)) frame.lonlat_to_metric(lon, lat, c, d);
            length = io::format_double(std::hypot(c - a, d - b));
        }
        std::string osmid = "0";
        if (auto it = ep.extra.find("osmid"); it != ep.extra.end()) osmid = it->second;
        const bool oneway = !sam.find_edge(t, s).has_value();
        o << "    <edge source=\"" << s << "\" target=\"" << t << "\" id=\"" << key << "\">\n";
        auto ed = [&](const char* k, const std::string& val) {
            o << "      <data key=\"e_" << k << "\">" << io::xml_escape(val) << "</data>\n";
        };
        ed("osmid", osmid);
        ed("length", length);
        ed("oneway", oneway ? "True" : "False");
        ed("sam_id", ep.id);
        ed("sam_behaviour", sam.behaviours().contains(ep.behaviour) ? sam.behaviours().name(ep.behaviour)
                                                                    : std::to_string(ep.behaviour));
        ed("sam_slot", std::to_string(ep.slot));
        o << "    </edge>\n";
    }
    o << "  </graph>\n</graphml>\n";
    return o.str();
}

}  // namespace sam::osm
