#include "sam/edit/session.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "sam/draw/draw.hpp"
#include "sam/graph/geometry.hpp"
#include "sam/graph/ops.hpp"
#include "sam/graph/validate.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/reference_json.hpp"
#include "sam/osm/osm.hpp"

namespace sam::edit {

namespace {

using nlohmann::json;

// --- request fields -----------------------------------------------------------------------

const json& field(const json& op, const char* key) {
    const auto it = op.find(key);
    if (it == op.end()) throw EditError(std::string("operation '") + op.value("op", std::string("?")) + "' needs \"" + key + "\"");
    return *it;
}

std::string text_field(const json& op, const char* key) {
    const json& v = field(op, key);
    if (!v.is_string()) throw EditError(std::string("\"") + key + "\" must be a string");
    return v.get<std::string>();
}

double number_field(const json& op, const char* key) {
    const json& v = field(op, key);
    if (!v.is_number()) throw EditError(std::string("\"") + key + "\" must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) throw EditError(std::string("\"") + key + "\" must be finite");
    return d;
}

bool flag_field(const json& op, const char* key, bool fallback) {
    const auto it = op.find(key);
    if (it == op.end()) return fallback;
    if (!it->is_boolean()) throw EditError(std::string("\"") + key + "\" must be true or false");
    return it->get<bool>();
}

NodeId node_of(const Sam& sam, const std::string& id) {
    const auto v = sam.find_node(id);
    if (!v) throw EditError("node '" + id + "' does not exist");
    return *v;
}

EdgeId edge_of(const Sam& sam, NodeId u, NodeId v) {
    const auto e = sam.find_edge(u, v);
    if (!e) throw EditError("edge " + sam.node(u).id + " -> " + sam.node(v).id + " does not exist");
    return *e;
}

NodeKind kind_field(const json& op) {
    const auto k = parse_node_kind(text_field(op, "kind"));
    if (!k) throw EditError("\"kind\" must be changepoint or destination");
    return *k;
}

int behaviour_field(const Sam& sam, const json& op) {
    const std::string name = text_field(op, "behaviour");
    const int b = sam.behaviours().index_of(name);
    if (b < 0) throw EditError("'" + name + "' is not a behaviour (" + sam.behaviours().to_spec() + ")");
    return b;
}

// --- ids ----------------------------------------------------------------------------------

// "<prefix><k>" for the first k >= start that no node (edge) uses.
std::string free_node_id(const Sam& sam) {
    std::size_t k = sam.num_nodes();
    while (sam.find_node("n" + std::to_string(k))) ++k;
    return "n" + std::to_string(k);
}

std::string free_edge_id(const Sam& sam) {
    std::set<std::string> ids;
    for (auto e : sam.edges()) ids.insert(sam.edge(e).id);
    std::size_t k = sam.num_edges();
    while (ids.count("e" + std::to_string(k))) ++k;
    return "e" + std::to_string(k);
}

EdgeId add_edge(Sam& sam, NodeId u, NodeId v, int behaviour, int slot) {
    EdgeProps p;
    p.id = free_edge_id(sam);
    p.behaviour = behaviour;
    p.slot = slot;
    return sam.add_edge(u, v, std::move(p));
}

void check_position(const Sam& sam, double x, double y) {
    const auto& p = sam.props();
    if (!inside_image(p, x, y)) {
        std::ostringstream m;
        m << "position (" << x << ", " << y << ") lies outside the " << p.image_width << " x " << p.image_height << " map";
        throw EditError(m.str());
    }
}

// The arm changepoints of a junction at (cx, cy) with arms through the given points, placed
// and joined as the OSM-derived ground truth places them (osm::build_sam): each arm
// changepoint `distance` px from the centre, turn edges by the turn angle arm -> centre ->
// other arm. New ids; the nodes and edges are added to sam. Returns the new node ids.
std::vector<std::string> add_junction(Sam& sam, double cx, double cy, const std::vector<std::pair<double, double>>& arms,
                                      double distance) {
    if (arms.size() < 2) throw EditError("a junction needs at least 2 arms");
    if (arms.size() > 6) throw EditError("a junction has at most 6 arms");
    if (!(distance > 0)) throw EditError("\"distance\" must be positive");
    osm::RoadNetwork net;
    osm::RoadNode centre;
    centre.kind = osm::RoadNodeKind::junction;
    centre.pos = {cx, cy, cx, cy};
    centre.arm_offset_m = distance;
    net.nodes.push_back(centre);
    osm::SamBuildOptions bo;
    for (const auto& [ax, ay] : arms) {
        const double len = std::hypot(ax - cx, ay - cy);
        if (len < 1.0) throw EditError("an arm point lies on the junction centre");
        for (const auto& n : net.nodes)
            if (n.kind == osm::RoadNodeKind::dead_end) {
                const double d = (n.pos.px - cx) * (ax - cx) + (n.pos.py - cy) * (ay - cy);
                const double ln = std::hypot(n.pos.px - cx, n.pos.py - cy);
                if (d / (ln * len) > std::cos(10.0 * std::numbers::pi / 180.0)) throw EditError("two arms point the same way");
            }
        // The arm's far end lies beyond the changepoint, so that arm_fraction never clamps it.
        const double reach = std::max(len, distance / bo.arm_fraction + 1.0);
        osm::RoadNode end;
        end.kind = osm::RoadNodeKind::dead_end;
        const double ex = cx + (ax - cx) / len * reach, ey = cy + (ay - cy) / len * reach;
        end.pos = {ex, ey, ex, ey};
        net.nodes.push_back(end);
        osm::Road road;
        road.from = 0;
        road.to = static_cast<int>(net.nodes.size()) - 1;
        road.line = {centre.pos, end.pos};
        net.roads.push_back(road);
    }
    const Sam cluster = osm::build_sam(net, bo);
    std::map<NodeId, NodeId> to_doc;
    std::vector<std::string> created;
    for (auto v : cluster.nodes()) {
        const auto& n = cluster.node(v);
        if (n.kind != NodeKind::changepoint) continue;
        check_position(sam, n.x, n.y);
        const std::string id = free_node_id(sam);
        to_doc[v] = sam.add_node(NodeKind::changepoint, n.x, n.y, id);
        created.push_back(id);
    }
    for (auto e : cluster.edges()) {
        const auto s = to_doc.find(cluster.source(e)), t = to_doc.find(cluster.target(e));
        if (s == to_doc.end() || t == to_doc.end()) continue;
        const int b = sam.behaviours().index_of(cluster.behaviours().name(cluster.edge(e).behaviour));
        if (b < 0) throw EditError("the junction helper needs the DECISION behaviours (turn-left, go-forward, turn-right)");
        add_edge(sam, s->second, t->second, b, cluster.edge(e).slot);
    }
    return created;
}


}  // namespace

// --- geometry -----------------------------------------------------------------------------

EdgeSuggestion suggest_edge(const Sam& sam, NodeId src, NodeId dst, double threshold_deg) {
    EdgeSuggestion out;
    const auto& set = sam.behaviours();
    const int fwd = set.index_of("go-forward");
    const auto& a = sam.node(src);
    const auto& b = sam.node(dst);
    struct Candidate {
        double dx, dy;
        int slot;  // -1: not a slot's heading
        const char* basis;
    };
    std::vector<Candidate> headings;
    if (fwd >= 0)
        for (int s = 0; s < 2; ++s)
            if (const auto h = slot_heading(sam, src, s, fwd, 1 - s)) headings.push_back({h->dx, h->dy, s, "slot-heading"});
    if (headings.empty())
        for (auto e : boost::make_iterator_range(boost::in_edges(src, sam.graph()))) {
            const auto w = sam.source(e);
            if (w == dst) continue;
            const auto& p = sam.node(w);
            const double len = std::hypot(a.x - p.x, a.y - p.y);
            if (len > 0) headings.push_back({(a.x - p.x) / len, (a.y - p.y) / len, -1, "arrival"});
        }
    double best = 1e9;
    for (const auto& h : headings) {
        const double t = turn_angle_deg(a.x - h.dx, a.y - h.dy, a.x, a.y, b.x, b.y);
        if (std::abs(t) < std::abs(best)) {
            best = t;
            out.turn_deg = t;
            out.slot = h.slot;
            out.basis = h.basis;
        }
    }
    out.behaviour = headings.empty() ? fwd : behaviour_from_turn(set, out.turn_deg, threshold_deg);
    if (headings.empty()) out.turn_deg = 0.0;
    if (out.slot < 0 || headings.empty()) out.slot = slot_towards(sam, src, dst, out.behaviour < 0 ? 0 : out.behaviour);
    return out;
}

double usual_arm_distance(const Sam& sam) {
    const auto& set = sam.behaviours();
    const int fwd = set.index_of("go-forward");
    std::vector<double> d;
    for (auto e : sam.edges()) {
        if (sam.edge(e).behaviour == fwd || !set.contains(sam.edge(e).behaviour)) continue;
        const auto& s = sam.node(sam.source(e));
        const auto& t = sam.node(sam.target(e));
        d.push_back(std::hypot(t.x - s.x, t.y - s.y) / std::sqrt(2.0));
    }
    if (d.size() >= 3) {
        std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
        return std::max(1.0, d[d.size() / 2]);
    }
    const auto& p = sam.props();
    const double side = std::max(p.image_width, p.image_height);
    return std::max(6.0, (p.map_type == "satellite" ? 0.02 : 0.035) * side);
}

// --- session ------------------------------------------------------------------------------

Session::Session(cv::Mat map, Sam start, SessionOptions options) : m_map(std::move(map)), m_doc(std::move(start)), m_opt(std::move(options)) {
    if (m_map.empty() || m_map.type() != CV_8UC3) throw EditError(m_opt.map_name + ": the map must be a non-empty 8-bit colour image");
    if (m_opt.output.empty() || m_opt.output == "-") throw EditError("the editor needs an output file (-o), not stdout");
    if (m_opt.history == 0) m_opt.history = 1;
    auto& p = m_doc.props();
    if (p.image_width > 0 && p.image_height > 0 && (p.image_width != m_map.cols || p.image_height != m_map.rows))
        throw EditError("the SAM records a " + std::to_string(p.image_width) + " x " + std::to_string(p.image_height) +
                        " image but the map " + m_opt.map_name + " is " + std::to_string(m_map.cols) + " x " +
                        std::to_string(m_map.rows));
    p.image_width = m_map.cols;
    p.image_height = m_map.rows;
    if (p.image.empty()) p.image = std::filesystem::path(m_opt.map_name).filename().string();
    m_disk = disk_content();
    if (m_disk && !m_opt.overwrite) throw EditError(m_opt.output + ": exists; give --overwrite to replace it when saving");
    m_written = m_opt.start_is_output && m_disk.has_value();
}

std::optional<std::string> Session::disk_content() const {
    std::error_code ec;
    if (!std::filesystem::exists(m_opt.output, ec)) return std::nullopt;
    return io::read_all(m_opt.output);
}

nlohmann::json Session::state() const {
    const auto& set = m_doc.behaviours();
    const auto& p = m_doc.props();
    json s;
    s["map"] = {{"name", m_opt.map_name}, {"width", m_map.cols}, {"height", m_map.rows}, {"type", p.map_type}};
    s["output"] = m_opt.output;
    s["format"] = m_opt.format == SaveFormat::reference ? "reference" : "graphml";
    const auto keys = draw::behaviour_tags(set);
    json bs = json::array();
    for (std::size_t b = 0; b < set.size(); ++b)
        bs.push_back({{"name", set.name(static_cast<int>(b))},
                      {"reverse", set.reverse(static_cast<int>(b))},
                      {"key", keys[b]},
                      {"color", draw::to_hex(draw::behaviour_color(set, static_cast<int>(b)))}});
    s["behaviours"] = bs;
    json nodes = json::array();
    for (auto v : m_doc.nodes()) {
        const auto& n = m_doc.node(v);
        nodes.push_back({{"id", n.id}, {"kind", to_string(n.kind)}, {"x", n.x}, {"y", n.y}});
    }
    s["nodes"] = nodes;
    json edges = json::array();
    for (auto e : m_doc.edges()) {
        const auto& ep = m_doc.edge(e);
        edges.push_back({{"id", ep.id},
                         {"src", m_doc.node(m_doc.source(e)).id},
                         {"dst", m_doc.node(m_doc.target(e)).id},
                         {"behaviour", ep.behaviour},
                         {"slot", ep.slot}});
    }
    s["edges"] = edges;
    const auto report = validate(m_doc);
    json issues = json::array();
    for (const auto& i : report.issues)
        issues.push_back({{"severity", i.severity == Severity::error ? "error" : "warning"},
                          {"code", i.code},
                          {"where", i.where},
                          {"message", i.message},
                          {"nodes", i.nodes},
                          {"edge", i.edge}});
    s["issues"] = issues;
    s["errors"] = report.errors();
    s["warnings"] = report.warnings();
    s["undo"] = m_undo.size();
    s["redo"] = m_redo.size();
    s["revision"] = m_revision;
    s["dirty"] = dirty();
    s["written"] = m_written;
    s["arm_distance"] = usual_arm_distance(m_doc);
    return s;
}

void Session::commit(Sam next) {
    m_undo.push_back(std::move(m_doc));
    if (m_undo.size() > m_opt.history) m_undo.pop_front();
    m_redo.clear();
    m_doc = std::move(next);
    ++m_revision;
}

// Undo and redo are the same move between the two stacks, in opposite directions.
bool Session::step(std::deque<Sam>& from, std::deque<Sam>& to) {
    if (from.empty()) return false;
    to.push_back(std::move(m_doc));
    m_doc = std::move(from.back());
    from.pop_back();
    ++m_revision;
    return true;
}

bool Session::undo() { return step(m_undo, m_redo); }
bool Session::redo() { return step(m_redo, m_undo); }

nlohmann::json Session::apply(const nlohmann::json& request) {
    if (!request.is_object()) throw EditError("the request must be a JSON object {\"ops\": [...]}");
    if (const auto rev = request.find("rev"); rev != request.end()) {
        if (!rev->is_number_integer() || rev->get<std::int64_t>() < 0) throw EditError("\"rev\" must be a revision number");
        if (rev->get<std::uint64_t>() != m_revision)
            throw EditError("the SAM changed since revision " + std::to_string(rev->get<std::uint64_t>()) +
                            " (another tab?); now at " + std::to_string(m_revision) + ": reload");
    }
    const auto ops = request.find("ops");
    if (ops == request.end() || !ops->is_array() || ops->empty()) throw EditError("\"ops\" must be a non-empty array");
    Sam next = m_doc;  // all or nothing: the document changes only when every op applied
    const auto& set = next.behaviours();
    json created = json::array();
    for (const auto& op : *ops) {
        if (!op.is_object()) throw EditError("each operation must be a JSON object");
        const std::string name = text_field(op, "op");
        if (name == "add-node") {
            const NodeKind kind = kind_field(op);
            const double x = number_field(op, "x"), y = number_field(op, "y");
            check_position(next, x, y);
            const std::string id = free_node_id(next);
            next.add_node(kind, x, y, id);
            created.push_back(id);
        } else if (name == "move") {
            const NodeId v = node_of(next, text_field(op, "id"));
            const double x = number_field(op, "x"), y = number_field(op, "y");
            check_position(next, x, y);
            next.node(v).x = x;
            next.node(v).y = y;
        } else if (name == "delete-node") {
            const NodeId v = node_of(next, text_field(op, "id"));
            next = filter_nodes(next, [&](NodeId w) { return w != v; });
        } else if (name == "set-kind") {
            const NodeId v = node_of(next, text_field(op, "id"));
            next.node(v).kind = kind_field(op);
        } else if (name == "add-edge") {
            const NodeId u = node_of(next, text_field(op, "src")), v = node_of(next, text_field(op, "dst"));
            if (u == v) throw EditError("an edge must join two different nodes");
            if (next.find_edge(u, v))
                throw EditError("edge " + next.node(u).id + " -> " + next.node(v).id + " exists already (set-behaviour relabels it)");
            int b = 0, slot = 0;
            if (text_field(op, "behaviour") == "suggest") {
                const auto s = suggest_edge(next, u, v);
                if (s.behaviour < 0) throw EditError("no suggestion: the behaviour set is not turn-left / go-forward / turn-right");
                b = s.behaviour;
                slot = s.slot;
            } else {
                b = behaviour_field(next, op);
                slot = slot_towards(next, u, v, b);
            }
            if (const auto it = op.find("slot"); it != op.end()) {
                if (!it->is_number_integer() || it->get<int>() < 0) throw EditError("\"slot\" must be a heading slot (0, 1, ...)");
                slot = it->get<int>();
            }
            add_edge(next, u, v, b, slot);
            if (flag_field(op, "reverse", true) && !next.find_edge(v, u)) {
                const int rb = set.reverse(b);
                add_edge(next, v, u, rb, slot_towards(next, v, u, rb));
            }
        } else if (name == "delete-edge") {
            const NodeId u = node_of(next, text_field(op, "src")), v = node_of(next, text_field(op, "dst"));
            boost::remove_edge(edge_of(next, u, v), next.graph());
            if (flag_field(op, "reverse", false))
                if (const auto r = next.find_edge(v, u)) boost::remove_edge(*r, next.graph());
        } else if (name == "set-behaviour") {
            const NodeId u = node_of(next, text_field(op, "src")), v = node_of(next, text_field(op, "dst"));
            const int b = behaviour_field(next, op);
            next.edge(edge_of(next, u, v)).behaviour = b;
            if (flag_field(op, "reverse", true))
                if (const auto r = next.find_edge(v, u)) next.edge(*r).behaviour = set.reverse(b);
        } else if (name == "junction") {
            const double x = number_field(op, "x"), y = number_field(op, "y");
            const json& arms = field(op, "arms");
            if (!arms.is_array()) throw EditError("\"arms\" must be an array of [x, y] points");
            std::vector<std::pair<double, double>> pts;
            for (const auto& a : arms) {
                if (!a.is_array() || a.size() != 2 || !a[0].is_number() || !a[1].is_number())
                    throw EditError("\"arms\" must be an array of [x, y] points");
                pts.emplace_back(a[0].get<double>(), a[1].get<double>());
            }
            const double d = op.contains("distance") ? number_field(op, "distance") : usual_arm_distance(next);
            for (auto& id : add_junction(next, x, y, pts, d)) created.push_back(id);
        } else if (name == "bidirectional") {
            make_bidirectional(next);
        } else {
            throw EditError("unknown operation '" + name + "'");
        }
    }
    commit(std::move(next));
    return {{"created", created}};
}

EdgeSuggestion Session::suggest(const std::string& src, const std::string& dst) const {
    const NodeId u = node_of(m_doc, src), v = node_of(m_doc, dst);
    if (u == v) throw EditError("an edge must join two different nodes");
    return suggest_edge(m_doc, u, v);
}

std::string Session::overlay_svg() const {
    draw::DrawOptions o;
    o.legend = false;
    o.line_scale = m_opt.line_scale;
    draw::Scene sc = draw::sam_scene(m_map, m_doc, o);
    sc.background = cv::Mat();
    sc.transparent = true;
    return draw::render_svg(sc);
}

std::vector<unsigned char> Session::map_png() const {
    std::vector<unsigned char> png;
    cv::imencode(".png", m_map, png);
    return png;
}

std::size_t Session::save(bool force) {
    const auto now = disk_content();
    if (!force && now != m_disk) {
        throw StaleFileError(m_opt.output + ": " + (now ? "changed" : "removed") +
                             " on disk since the editor loaded or last saved it; not overwritten (save with force to replace it)");
    }
    Sam out = m_doc;
    out.props().provenance.tool = "sam-annotate edit --serve";
    const std::string text = m_opt.format == SaveFormat::reference ? io::to_reference_json(out) : io::to_graphml(out);
    io::write_all(m_opt.output, text, true);
    m_disk = text;
    m_saved_revision = m_revision;
    m_written = true;
    return text.size();
}

}  // namespace sam::edit
