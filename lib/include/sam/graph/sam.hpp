// The Scene Action Map: a directed graph of changepoint and destination nodes joined by
// edges labelled with navigation behaviours (SYSTEM.md section 1).
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <boost/graph/adjacency_list.hpp>

namespace sam {

enum class NodeKind { changepoint, destination };

// "changepoint" / "destination"; parse also accepts the reference name "place".
const char* to_string(NodeKind kind);
std::optional<NodeKind> parse_node_kind(const std::string& text);

// A behaviour set is data: names plus, for each behaviour, the behaviour of the reverse edge
// (turn-left reversed is turn-right, go-forward reversed is go-forward).
class BehaviourSet {
public:
    // The DECISION set of the paper: turn-left (0), go-forward (1), turn-right (2).
    static BehaviourSet decision();

    BehaviourSet() = default;
    // names[i] reverses to names[reverse[i]]. Throws std::invalid_argument when the sizes
    // differ, a name repeats or is empty, or reverse is not an involution.
    BehaviourSet(std::vector<std::string> names, std::vector<int> reverse);

    std::size_t size() const { return m_names.size(); }
    const std::string& name(int b) const { return m_names.at(static_cast<std::size_t>(b)); }
    const std::vector<std::string>& names() const { return m_names; }
    const std::vector<int>& reverses() const { return m_reverse; }
    int reverse(int b) const { return m_reverse.at(static_cast<std::size_t>(b)); }
    // Index of a behaviour name, or -1.
    int index_of(const std::string& name) const;
    bool contains(int b) const { return b >= 0 && static_cast<std::size_t>(b) < m_names.size(); }
    // The behaviour that mirroring a map (left-right flip) maps b to: a behaviour whose name
    // contains "left" maps to the one with "right" in its place, and back; others to themselves.
    int mirrored(int b) const;

    // "turn-left:turn-right,go-forward:go-forward,turn-right:turn-left".
    std::string to_spec() const;
    static BehaviourSet from_spec(const std::string& spec);

    friend bool operator==(const BehaviourSet&, const BehaviourSet&) = default;

private:
    std::vector<std::string> m_names;
    std::vector<int> m_reverse;
};

struct NodeProps {
    std::string id;                  // unique, stable across tools (GraphML node id)
    NodeKind kind = NodeKind::changepoint;
    double x = 0.0;                  // pixel column, image coordinates
    double y = 0.0;                  // pixel row, image coordinates (y down)
    std::optional<double> score;     // predictor confidence
    std::optional<double> geo_x;     // position in the graph's CRS (lon or easting)
    std::optional<double> geo_y;     // position in the graph's CRS (lat or northing)
    std::map<std::string, std::string> extra;  // attributes of other tools, kept verbatim
};

struct EdgeProps {
    std::string id;                  // unique edge id (Gephi needs one)
    int behaviour = 0;               // index into the graph's BehaviourSet
    int slot = 0;                    // heading slot at the source node
    std::optional<double> score;     // predictor confidence
    std::optional<double> scale;     // crop scale (px) of the phi_edge network that found it
    std::map<std::string, std::string> extra;
};

struct Provenance {
    std::string tool;
    std::string version;
    std::string model;
    std::string parameters;          // free text or JSON
};

struct GraphProps {
    BehaviourSet behaviours = BehaviourSet::decision();
    std::string image;               // map image name (as given, no directories required)
    int image_width = 0;             // 0 = unknown
    int image_height = 0;
    std::string map_type;            // sketch / floorplan / satellite, "" = unknown
    std::string crs;                 // WKT, EPSG:code or PROJ string; "" = not georeferenced
    std::optional<std::array<double, 6>> geotransform;  // GDAL order: x0, dx/dcol, dx/drow, y0, dy/dcol, dy/drow
    Provenance provenance;
    std::map<std::string, std::string> extra;
};

using SamGraph = boost::adjacency_list<boost::vecS, boost::vecS, boost::bidirectionalS,
                                       NodeProps, EdgeProps, GraphProps>;
using NodeId = SamGraph::vertex_descriptor;
using EdgeId = SamGraph::edge_descriptor;

// A SAM with convenience operations on top of the Boost graph. The Boost graph stays public
// (graph()) so that Boost.Graph algorithms apply directly.
class Sam {
public:
    Sam() = default;
    explicit Sam(BehaviourSet behaviours) { m_g[boost::graph_bundle].behaviours = std::move(behaviours); }

    SamGraph& graph() { return m_g; }
    const SamGraph& graph() const { return m_g; }
    GraphProps& props() { return m_g[boost::graph_bundle]; }
    const GraphProps& props() const { return m_g[boost::graph_bundle]; }
    const BehaviourSet& behaviours() const { return props().behaviours; }

    std::size_t num_nodes() const { return boost::num_vertices(m_g); }
    std::size_t num_edges() const { return boost::num_edges(m_g); }

    // Adds a node; an empty id becomes "n<index>".
    NodeId add_node(NodeProps props);
    NodeId add_node(NodeKind kind, double x, double y, std::string id = {});
    // Adds an edge; an empty id becomes "e<index>".
    EdgeId add_edge(NodeId src, NodeId dst, EdgeProps props);
    EdgeId add_edge(NodeId src, NodeId dst, int behaviour, int slot, std::string id = {});

    NodeProps& node(NodeId v) { return m_g[v]; }
    const NodeProps& node(NodeId v) const { return m_g[v]; }
    EdgeProps& edge(EdgeId e) { return m_g[e]; }
    const EdgeProps& edge(EdgeId e) const { return m_g[e]; }
    NodeId source(EdgeId e) const { return boost::source(e, m_g); }
    NodeId target(EdgeId e) const { return boost::target(e, m_g); }

    // Node by id, if present (linear index built lazily; invalidated by add_node).
    std::optional<NodeId> find_node(const std::string& id) const;
    // First edge src -> dst, if any.
    std::optional<EdgeId> find_edge(NodeId src, NodeId dst) const;

    std::vector<NodeId> nodes() const;
    std::vector<EdgeId> edges() const;  // in a stable order: by source, then insertion

    // Number of nodes of a kind.
    std::size_t count(NodeKind kind) const;

private:
    SamGraph m_g;
    mutable std::map<std::string, NodeId> m_index;
    mutable bool m_index_valid = false;
};

// Removes every edge, keeping nodes and graph properties.
void clear_edges(Sam& sam);

// A copy with only the nodes for which keep(v) is true (and the edges between them).
Sam filter_nodes(const Sam& sam, const std::function<bool(NodeId)>& keep);

}  // namespace sam
