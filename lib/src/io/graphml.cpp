#include "sam/io/graphml.hpp"

#include <charconv>
#include <cstring>
#include <cmath>
#include <map>
#include <optional>
#include <ostream>
#include <sstream>
#include <vector>

#include <expat.h>

#include "sam/io/xml.hpp"

#include "sam/error.hpp"
#include "sam/io/file.hpp"

namespace sam::io {

std::string format_double(double v) {
    if (std::isnan(v)) return "NaN";
    if (std::isinf(v)) return v > 0 ? "INF" : "-INF";
    char buf[64];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, res.ptr);
}

namespace {

// ---------------------------------------------------------------- writing

struct KeyDef {
    const char* id;
    const char* domain;
    const char* name;
    const char* type;
};

// The fixed schema, in the order it is written.
constexpr KeyDef graph_keys[] = {
    {"g_behaviours", "graph", "behaviours", "string"},
    {"g_image", "graph", "image", "string"},
    {"g_image_width", "graph", "image_width", "int"},
    {"g_image_height", "graph", "image_height", "int"},
    {"g_map_type", "graph", "map_type", "string"},
    {"g_crs", "graph", "crs", "string"},
    {"g_geotransform", "graph", "geotransform", "string"},
    {"g_tool", "graph", "provenance_tool", "string"},
    {"g_version", "graph", "provenance_version", "string"},
    {"g_model", "graph", "provenance_model", "string"},
    {"g_parameters", "graph", "provenance_parameters", "string"},
};
constexpr KeyDef node_keys[] = {
    {"n_kind", "node", "kind", "string"},
    {"n_x", "node", "x", "double"},
    {"n_y", "node", "y", "double"},
    {"n_score", "node", "score", "double"},
    {"n_geo_x", "node", "geo_x", "double"},
    {"n_geo_y", "node", "geo_y", "double"},
};
constexpr KeyDef edge_keys[] = {
    {"e_behaviour", "edge", "behaviour", "string"},
    {"e_slot", "edge", "slot", "int"},
    {"e_score", "edge", "score", "double"},
    {"e_scale", "edge", "scale", "double"},
};

void data(std::ostream& out, const char* indent, const std::string& key, const std::string& value) {
    out << indent << "<data key=\"" << xml_escape(key) << "\">" << xml_escape(value) << "</data>\n";
}

}  // namespace

void write_graphml(const Sam& sam, std::ostream& out) {
    const auto& gp = sam.props();
    const auto& set = sam.behaviours();

    // Keys for attributes of other tools: one per (domain, name), typed string.
    std::map<std::string, std::string> extra_graph, extra_node, extra_edge;  // name -> key id
    for (const auto& [k, v] : gp.extra) extra_graph.emplace(k, "");
    for (auto v : sam.nodes())
        for (const auto& [k, val] : sam.node(v).extra) extra_node.emplace(k, "");
    for (auto e : sam.edges())
        for (const auto& [k, val] : sam.edge(e).extra) extra_edge.emplace(k, "");
    int counter = 0;
    for (auto* m : {&extra_graph, &extra_node, &extra_edge})
        for (auto& [k, id] : *m) id = "x" + std::to_string(counter++);

    out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
           "<graphml xmlns=\"http://graphml.graphdrawing.org/xmlns\" "
           "xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
           "xsi:schemaLocation=\"http://graphml.graphdrawing.org/xmlns "
           "http://graphml.graphdrawing.org/xmlns/1.0/graphml.xsd\">\n";
    auto key_line = [&](const std::string& id, const char* domain, const std::string& name, const char* type) {
        out << "  <key id=\"" << xml_escape(id) << "\" for=\"" << domain << "\" attr.name=\"" << xml_escape(name)
            << "\" attr.type=\"" << type << "\"/>\n";
    };
    for (const auto& k : graph_keys) key_line(k.id, k.domain, k.name, k.type);
    for (const auto& k : node_keys) key_line(k.id, k.domain, k.name, k.type);
    for (const auto& k : edge_keys) key_line(k.id, k.domain, k.name, k.type);
    for (const auto& [name, id] : extra_graph) key_line(id, "graph", name, "string");
    for (const auto& [name, id] : extra_node) key_line(id, "node", name, "string");
    for (const auto& [name, id] : extra_edge) key_line(id, "edge", name, "string");

    out << "  <graph id=\"G\" edgedefault=\"directed\">\n";
    const char* gi = "    ";
    data(out, gi, "g_behaviours", set.to_spec());
    if (!gp.image.empty()) data(out, gi, "g_image", gp.image);
    if (gp.image_width > 0) data(out, gi, "g_image_width", std::to_string(gp.image_width));
    if (gp.image_height > 0) data(out, gi, "g_image_height", std::to_string(gp.image_height));
    if (!gp.map_type.empty()) data(out, gi, "g_map_type", gp.map_type);
    if (!gp.crs.empty()) data(out, gi, "g_crs", gp.crs);
    if (gp.geotransform) {
        std::string t;
        for (double d : *gp.geotransform) t += (t.empty() ? "" : " ") + format_double(d);
        data(out, gi, "g_geotransform", t);
    }
    if (!gp.provenance.tool.empty()) data(out, gi, "g_tool", gp.provenance.tool);
    if (!gp.provenance.version.empty()) data(out, gi, "g_version", gp.provenance.version);
    if (!gp.provenance.model.empty()) data(out, gi, "g_model", gp.provenance.model);
    if (!gp.provenance.parameters.empty()) data(out, gi, "g_parameters", gp.provenance.parameters);
    for (const auto& [k, v] : gp.extra) data(out, gi, extra_graph.at(k), v);

    const char* di = "      ";
    for (auto v : sam.nodes()) {
        const auto& n = sam.node(v);
        out << "    <node id=\"" << xml_escape(n.id) << "\">\n";
        data(out, di, "n_kind", to_string(n.kind));
        data(out, di, "n_x", format_double(n.x));
        data(out, di, "n_y", format_double(n.y));
        if (n.score) data(out, di, "n_score", format_double(*n.score));
        if (n.geo_x) data(out, di, "n_geo_x", format_double(*n.geo_x));
        if (n.geo_y) data(out, di, "n_geo_y", format_double(*n.geo_y));
        for (const auto& [k, val] : n.extra) data(out, di, extra_node.at(k), val);
        out << "    </node>\n";
    }
    for (auto e : sam.edges()) {
        const auto& ep = sam.edge(e);
        out << "    <edge id=\"" << xml_escape(ep.id) << "\" source=\"" << xml_escape(sam.node(sam.source(e)).id)
            << "\" target=\"" << xml_escape(sam.node(sam.target(e)).id) << "\">\n";
        data(out, di, "e_behaviour", set.contains(ep.behaviour) ? set.name(ep.behaviour) : std::to_string(ep.behaviour));
        data(out, di, "e_slot", std::to_string(ep.slot));
        if (ep.score) data(out, di, "e_score", format_double(*ep.score));
        if (ep.scale) data(out, di, "e_scale", format_double(*ep.scale));
        for (const auto& [k, val] : ep.extra) data(out, di, extra_edge.at(k), val);
        out << "    </edge>\n";
    }
    out << "  </graph>\n</graphml>\n";
}

std::string to_graphml(const Sam& sam) {
    std::ostringstream out;
    write_graphml(sam, out);
    return out.str();
}

void write_graphml(const Sam& sam, const std::string& path, bool overwrite) {
    OutputFile out(path, overwrite);
    write_graphml(sam, out.stream());
    out.commit();
}

// ---------------------------------------------------------------- reading

namespace {

struct Key {
    std::string domain;  // graph, node, edge, all
    std::string name;
    std::string type;
    std::optional<std::string> def;
};

struct PendingNode {
    std::string id;
    long line = 0;
    std::map<std::string, std::string> values;  // attr.name -> text
};

struct PendingEdge {
    std::string id, source, target;
    long line = 0;
    std::map<std::string, std::string> values;
};

enum class Scope { none, graph, node, edge, key, other };

struct Parser {
    std::string name;
    XML_Parser xml = nullptr;
    std::map<std::string, Key> keys;
    std::map<std::string, std::string> graph_values;
    std::vector<PendingNode> nodes;
    std::vector<PendingEdge> edges;
    int graph_depth = 0;
    int graphs_seen = 0;
    bool seen_root = false;
    bool directed = true;
    Scope scope = Scope::none;
    std::string current_key;  // key id of the open <data> or <key> (for <default>)
    bool in_data = false, in_default = false;
    std::string text;
    std::optional<FormatError> error;

    long line() const { return static_cast<long>(XML_GetCurrentLineNumber(xml)); }

    void fail(const std::string& what) {
        if (!error) error.emplace(name, line(), what);
        XML_StopParser(xml, XML_FALSE);
    }

    static const char* attr(const XML_Char** atts, const char* key) {
        for (int i = 0; atts[i]; i += 2)
            if (std::strcmp(atts[i], key) == 0) return atts[i + 1];
        return nullptr;
    }

    // Element names may carry a namespace prefix (expat without namespace processing).
    static std::string local(const char* el) {
        const char* colon = std::strrchr(el, ':');
        return colon ? colon + 1 : el;
    }

    void start(const char* el_raw, const XML_Char** atts) {
        if (error) return;
        const std::string el = local(el_raw);
        if (!seen_root) {
            if (el != "graphml") return fail("root element is <" + el + ">, expected <graphml>");
            seen_root = true;
            return;
        }
        if (in_data || in_default) return fail("unexpected element <" + el + "> inside <data>");
        if (el == "key") {
            const char* id = attr(atts, "id");
            if (!id) return fail("<key> without id");
            Key k;
            const char* f = attr(atts, "for");
            k.domain = f ? f : "all";
            const char* n = attr(atts, "attr.name");
            k.name = n ? n : id;
            const char* t = attr(atts, "attr.type");
            k.type = t ? t : "string";
            keys[id] = k;
            current_key = id;
            scope = Scope::key;
        } else if (el == "default") {
            if (scope != Scope::key) return fail("<default> outside <key>");
            in_default = true;
            text.clear();
        } else if (el == "graph") {
            if (graph_depth > 0) return fail("nested graphs are not supported");
            if (++graphs_seen > 1) return fail("more than one <graph>: a SAM file holds one graph");
            ++graph_depth;
            const char* ed = attr(atts, "edgedefault");
            directed = !(ed && std::strcmp(ed, "undirected") == 0);
            if (!directed) return fail("graph is undirected: a SAM is a directed graph");
            scope = Scope::graph;
        } else if (el == "node") {
            if (graph_depth == 0) return fail("<node> outside <graph>");
            const char* id = attr(atts, "id");
            if (!id) return fail("<node> without id");
            nodes.push_back({id, line(), {}});
            scope = Scope::node;
        } else if (el == "edge") {
            if (graph_depth == 0) return fail("<edge> outside <graph>");
            const char* s = attr(atts, "source");
            const char* t = attr(atts, "target");
            if (!s || !t) return fail("<edge> without source or target");
            const char* d = attr(atts, "directed");
            if (d && std::strcmp(d, "false") == 0) return fail("undirected <edge>: a SAM is a directed graph");
            const char* id = attr(atts, "id");
            edges.push_back({id ? id : "", s, t, line(), {}});
            scope = Scope::edge;
        } else if (el == "data") {
            const char* k = attr(atts, "key");
            if (!k) return fail("<data> without key");
            current_key = k;
            in_data = true;
            text.clear();
        } else if (el == "hyperedge") {
            return fail("hyperedges are not supported");
        } else {
            // Unknown elements (port, desc, yEd extensions) are ignored with their content.
            scope = scope == Scope::none ? Scope::other : scope;
        }
    }

    void end(const char* el_raw) {
        if (error) return;
        const std::string el = local(el_raw);
        if (el == "default" && in_default) {
            keys[current_key].def = text;
            in_default = false;
        } else if (el == "data" && in_data) {
            in_data = false;
            const auto it = keys.find(current_key);
            if (it == keys.end()) return fail("<data> refers to undeclared key '" + current_key + "'");
            const std::string& attr_name = it->second.name;
            switch (scope) {
                case Scope::graph: graph_values[attr_name] = text; break;
                case Scope::node: nodes.back().values[attr_name] = text; break;
                case Scope::edge: edges.back().values[attr_name] = text; break;
                default: break;  // data on graphml root or elsewhere: ignored
            }
        } else if (el == "node" || el == "edge" || el == "key") {
            scope = graph_depth > 0 ? Scope::graph : Scope::none;
        } else if (el == "graph") {
            --graph_depth;
            scope = Scope::none;
        }
    }

    void chars(const XML_Char* s, int len) {
        if (in_data || in_default) text.append(s, static_cast<std::size_t>(len));
    }
};

double parse_number(const std::string& text, const std::string& file, long line, const std::string& what) {
    std::string t = text;
    const auto b = t.find_first_not_of(" \t\r\n");
    const auto e = t.find_last_not_of(" \t\r\n");
    t = b == std::string::npos ? std::string() : t.substr(b, e - b + 1);
    if (t == "NaN" || t == "nan") return std::nan("");
    if (t == "INF" || t == "inf") return INFINITY;
    if (t == "-INF" || t == "-inf") return -INFINITY;
    double v = 0;
    const auto res = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || res.ec != std::errc() || res.ptr != t.data() + t.size())
        throw FormatError(file, line, what + ": '" + text + "' is not a number");
    return v;
}

int parse_int(const std::string& text, const std::string& file, long line, const std::string& what) {
    const double d = parse_number(text, file, line, what);
    if (!std::isfinite(d) || d != std::floor(d) || std::fabs(d) > 1e9)
        throw FormatError(file, line, what + ": '" + text + "' is not an integer");
    return static_cast<int>(d);
}

}  // namespace

Sam parse_graphml(const std::string& input, const std::string& name) {
    Parser p;
    p.name = name;
    p.xml = XML_ParserCreate("UTF-8");
    if (!p.xml) throw Error("cannot create XML parser");
    XML_SetUserData(p.xml, &p);
    XML_SetElementHandler(
        p.xml, [](void* u, const XML_Char* el, const XML_Char** atts) { static_cast<Parser*>(u)->start(el, atts); },
        [](void* u, const XML_Char* el) { static_cast<Parser*>(u)->end(el); });
    XML_SetCharacterDataHandler(p.xml, [](void* u, const XML_Char* s, int len) { static_cast<Parser*>(u)->chars(s, len); });
    // A SAM has no use for DTD entities: refusing their declaration stops entity expansion (billion
    // laughs) and external entities (file contents) alike, instead of silently dropping references.
    XML_SetEntityDeclHandler(p.xml, [](void* u, const XML_Char* entity, int, const XML_Char*, int, const XML_Char*,
                                       const XML_Char*, const XML_Char*, const XML_Char*) {
        static_cast<Parser*>(u)->fail(std::string("entity declaration '") + entity +
                                      "': DTD entities are not allowed in a SAM");
    });
    const auto status = XML_Parse(p.xml, input.data(), static_cast<int>(input.size()), XML_TRUE);
    if (status == XML_STATUS_ERROR && !p.error) {
        const long line = static_cast<long>(XML_GetCurrentLineNumber(p.xml));
        std::string what = XML_ErrorString(XML_GetErrorCode(p.xml));
        if (input.empty()) what = "empty file";
        p.error.emplace(name, line, "malformed XML: " + what);
    }
    XML_ParserFree(p.xml);
    if (p.error) throw *p.error;
    if (!p.seen_root) throw FormatError(name, 0, "not GraphML: no <graphml> element");
    if (p.graphs_seen == 0) throw FormatError(name, 0, "no <graph> element");

    // Defaults from <key><default>.
    auto value = [&](const std::map<std::string, std::string>& values, const std::string& domain,
                     const std::string& attr_name) -> std::optional<std::string> {
        const auto it = values.find(attr_name);
        if (it != values.end()) return it->second;
        for (const auto& [id, k] : p.keys)
            if (k.name == attr_name && (k.domain == domain || k.domain == "all") && k.def) return k.def;
        return std::nullopt;
    };

    Sam sam;
    auto& gp = sam.props();
    {
        const auto& gv = p.graph_values;
        const long gl = 0;
        if (auto b = value(gv, "graph", "behaviours")) {
            try {
                gp.behaviours = BehaviourSet::from_spec(*b);
            } catch (const std::invalid_argument& e) {
                throw FormatError(name, gl, std::string("graph attribute behaviours: ") + e.what());
            }
        }
        std::map<std::string, std::string> rest = gv;
        for (const char* k : {"behaviours", "image", "image_width", "image_height", "map_type", "crs", "geotransform",
                              "provenance_tool", "provenance_version", "provenance_model", "provenance_parameters"})
            rest.erase(k);
        if (auto v = value(gv, "graph", "image")) gp.image = *v;
        if (auto v = value(gv, "graph", "image_width")) gp.image_width = parse_int(*v, name, gl, "graph attribute image_width");
        if (auto v = value(gv, "graph", "image_height")) gp.image_height = parse_int(*v, name, gl, "graph attribute image_height");
        if (auto v = value(gv, "graph", "map_type")) gp.map_type = *v;
        if (auto v = value(gv, "graph", "crs")) gp.crs = *v;
        if (auto v = value(gv, "graph", "geotransform")) {
            std::istringstream in(*v);
            std::array<double, 6> t{};
            std::string tok;
            int n = 0;
            while (in >> tok) {
                if (n == 6) throw FormatError(name, gl, "graph attribute geotransform: more than 6 numbers");
                t[static_cast<std::size_t>(n++)] = parse_number(tok, name, gl, "graph attribute geotransform");
            }
            if (n != 6) throw FormatError(name, gl, "graph attribute geotransform: expected 6 numbers, got " + std::to_string(n));
            gp.geotransform = t;
        }
        if (auto v = value(gv, "graph", "provenance_tool")) gp.provenance.tool = *v;
        if (auto v = value(gv, "graph", "provenance_version")) gp.provenance.version = *v;
        if (auto v = value(gv, "graph", "provenance_model")) gp.provenance.model = *v;
        if (auto v = value(gv, "graph", "provenance_parameters")) gp.provenance.parameters = *v;
        gp.extra = std::move(rest);
    }

    std::map<std::string, NodeId> ids;
    for (auto& pn : p.nodes) {
        NodeProps n;
        n.id = pn.id;
        const std::string where = "node '" + pn.id + "'";
        if (auto k = value(pn.values, "node", "kind")) {
            const auto kind = parse_node_kind(*k);
            if (!kind) throw FormatError(name, pn.line, where + ": unknown kind '" + *k + "' (changepoint or destination)");
            n.kind = *kind;
        }
        const auto x = value(pn.values, "node", "x");
        const auto y = value(pn.values, "node", "y");
        if (!x || !y) throw FormatError(name, pn.line, where + " has no pixel position (attributes x and y)");
        n.x = parse_number(*x, name, pn.line, where + " x");
        n.y = parse_number(*y, name, pn.line, where + " y");
        if (auto v = value(pn.values, "node", "score")) n.score = parse_number(*v, name, pn.line, where + " score");
        if (auto v = value(pn.values, "node", "geo_x")) n.geo_x = parse_number(*v, name, pn.line, where + " geo_x");
        if (auto v = value(pn.values, "node", "geo_y")) n.geo_y = parse_number(*v, name, pn.line, where + " geo_y");
        for (auto& [k, v] : pn.values)
            if (k != "kind" && k != "x" && k != "y" && k != "score" && k != "geo_x" && k != "geo_y") n.extra[k] = v;
        const auto v = sam.add_node(std::move(n));
        // Edges name nodes by id: with two nodes of one id they could not tell which they mean.
        if (!ids.emplace(pn.id, v).second) throw FormatError(name, pn.line, where + ": node id appears more than once");
    }

    const auto& set = gp.behaviours;
    for (auto& pe : p.edges) {
        const auto s = ids.find(pe.source);
        const auto t = ids.find(pe.target);
        const std::string where = "edge " + (pe.id.empty() ? std::string() : "'" + pe.id + "' ") + pe.source + " -> " + pe.target;
        if (s == ids.end()) throw FormatError(name, pe.line, where + ": source node '" + pe.source + "' does not exist");
        if (t == ids.end()) throw FormatError(name, pe.line, where + ": target node '" + pe.target + "' does not exist");
        EdgeProps e;
        e.id = pe.id;
        const auto b = value(pe.values, "edge", "behaviour");
        if (!b) throw FormatError(name, pe.line, where + " has no behaviour");
        e.behaviour = set.index_of(*b);
        if (e.behaviour < 0) {
            int idx = -1;
            try {
                idx = parse_int(*b, name, pe.line, where);
            } catch (const FormatError&) {
            }
            if (!set.contains(idx))
                throw FormatError(name, pe.line, where + ": behaviour '" + *b + "' is not in the behaviour set (" + set.to_spec() + ")");
            e.behaviour = idx;
        }
        if (auto v = value(pe.values, "edge", "slot")) e.slot = parse_int(*v, name, pe.line, where + " slot");
        if (auto v = value(pe.values, "edge", "score")) e.score = parse_number(*v, name, pe.line, where + " score");
        if (auto v = value(pe.values, "edge", "scale")) e.scale = parse_number(*v, name, pe.line, where + " scale");
        for (auto& [k, v] : pe.values)
            if (k != "behaviour" && k != "slot" && k != "score" && k != "scale") e.extra[k] = v;
        sam.add_edge(s->second, t->second, std::move(e));
    }
    return sam;
}

Sam read_graphml(const std::string& path) { return parse_graphml(read_all(path), display_name(path)); }

void require_finite_positions(const Sam& sam, const std::string& name) {
    for (auto v : sam.nodes()) {
        const auto& n = sam.node(v);
        if (!std::isfinite(n.x) || !std::isfinite(n.y))
            throw FormatError(name, 0, "node '" + n.id + "' has no finite position (" + format_double(n.x) + ", " +
                                           format_double(n.y) + ")");
    }
}

}  // namespace sam::io
