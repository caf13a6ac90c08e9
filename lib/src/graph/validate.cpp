#include "sam/graph/validate.hpp"

#include <cmath>
#include <map>
#include <set>
#include <sstream>

namespace sam {

std::size_t ValidationReport::errors() const {
    std::size_t n = 0;
    for (const auto& i : issues) n += i.severity == Severity::error;
    return n;
}

std::size_t ValidationReport::warnings() const { return issues.size() - errors(); }

std::string ValidationReport::to_text() const {
    std::ostringstream out;
    for (const auto& i : issues)
        out << (i.severity == Severity::error ? "error" : "warning") << ": " << i.where << ": "
            << i.message << " [" << i.code << "]\n";
    out << (valid() ? "valid" : "INVALID") << ": " << errors() << " error(s), " << warnings()
        << " warning(s)\n";
    return out.str();
}

namespace {

std::string node_where(const Sam& sam, NodeId v) { return "node " + sam.node(v).id; }

std::string edge_where(const Sam& sam, EdgeId e) {
    return "edge " + sam.edge(e).id + " (" + sam.node(sam.source(e)).id + " -> " +
           sam.node(sam.target(e)).id + ")";
}

}  // namespace

bool inside_image(const GraphProps& p, double x, double y) {
    if (p.image_width <= 0 || p.image_height <= 0) return true;
    return x >= -0.5 && y >= -0.5 && x <= p.image_width - 0.5 && y <= p.image_height - 0.5;
}

ValidationReport validate(const Sam& sam, const ValidationOptions& options) {
    ValidationReport report;
    auto add = [&](Severity s, std::string code, std::string where, std::string msg) {
        report.issues.push_back({s, std::move(code), std::move(where), std::move(msg), {}, {}});
    };
    auto add_node = [&](Severity s, std::string code, NodeId v, std::string msg) {
        report.issues.push_back({s, std::move(code), node_where(sam, v), std::move(msg), {sam.node(v).id}, {}});
    };
    auto add_edge = [&](Severity s, std::string code, EdgeId e, std::string msg) {
        report.issues.push_back({s, std::move(code), edge_where(sam, e), std::move(msg),
                                 {sam.node(sam.source(e)).id, sam.node(sam.target(e)).id}, sam.edge(e).id});
    };
    const auto& set = sam.behaviours();
    const auto& gp = sam.props();
    const auto& g = sam.graph();

    if (set.size() == 0) add(Severity::error, "empty-behaviour-set", "graph", "the behaviour set is empty");
    if (sam.num_nodes() == 0) add(Severity::error, "empty-graph", "graph", "the SAM has no nodes");

    std::map<std::string, std::size_t> node_ids;
    for (auto v : sam.nodes()) {
        const auto& n = sam.node(v);
        if (n.id.empty()) add(Severity::error, "empty-id", "node #" + std::to_string(v), "node has no id");
        else if (++node_ids[n.id] == 2) add_node(Severity::error, "duplicate-id", v, "node id appears more than once");
        if (!std::isfinite(n.x) || !std::isfinite(n.y)) {
            add_node(Severity::error, "non-finite-position", v, "pixel position is not finite");
        } else if (options.check_image_bounds && !inside_image(gp, n.x, n.y)) {
            std::ostringstream m;
            m.precision(10);
            m << "position (" << n.x << ", " << n.y << ") lies outside the " << gp.image_width << " x "
              << gp.image_height << " image";
            add_node(Severity::error, "outside-image", v, m.str());
        }
        if (n.score && !std::isfinite(*n.score)) add_node(Severity::error, "non-finite-score", v, "score is not finite");
        if ((n.geo_x && !std::isfinite(*n.geo_x)) || (n.geo_y && !std::isfinite(*n.geo_y)))
            add_node(Severity::error, "non-finite-position", v, "geographic position is not finite");
        if (n.kind == NodeKind::destination) {
            const auto deg = boost::out_degree(v, g);
            if (deg != 1)
                add_node(Severity::error, "destination-out-degree", v,
                    "destination has out-degree " + std::to_string(deg) + ", expected 1");
        }
    }

    std::map<std::string, std::size_t> edge_ids;
    for (auto v : sam.nodes()) {
        // (slot, behaviour) -> edges, and target -> count, at this node.
        std::map<std::pair<int, int>, std::vector<EdgeId>> by_slot;
        std::map<NodeId, int> targets;
        for (auto e : boost::make_iterator_range(boost::out_edges(v, g))) {
            const auto& ep = sam.edge(e);
            const auto t = sam.target(e);
            if (ep.id.empty()) add_edge(Severity::error, "empty-id", e, "edge has no id");
            else if (++edge_ids[ep.id] == 2) add_edge(Severity::error, "duplicate-id", e, "edge id appears more than once");
            if (t == v) add_edge(Severity::error, "self-loop", e, "edge joins a node to itself");
            if (++targets[t] == 2) add_edge(Severity::error, "duplicate-edge", e, "more than one edge between the same ordered pair of nodes");
            if (!set.contains(ep.behaviour)) {
                add_edge(Severity::error, "unknown-behaviour", e,
                    "behaviour index " + std::to_string(ep.behaviour) + " is outside the behaviour set");
                continue;
            }
            if (ep.slot < 0) add_edge(Severity::error, "bad-slot", e, "heading slot is negative");
            if (ep.score && !std::isfinite(*ep.score)) add_edge(Severity::error, "non-finite-score", e, "score is not finite");
            by_slot[{ep.slot, ep.behaviour}].push_back(e);

            // Reverse edge.
            const auto rev = sam.find_edge(t, v);
            if (!rev) {
                add_edge(options.missing_reverse_is_error ? Severity::error : Severity::warning, "missing-reverse",
                    e, "no reverse edge " + sam.node(t).id + " -> " + sam.node(v).id);
            } else {
                const int rb = sam.edge(*rev).behaviour;
                if (set.contains(rb) && rb != set.reverse(ep.behaviour))
                    add_edge(options.inconsistent_reverse_is_error ? Severity::error : Severity::warning,
                        "inconsistent-reverse", e,
                        "behaviour " + set.name(ep.behaviour) + " but reverse edge " + sam.edge(*rev).id +
                            " has " + set.name(rb) + ", expected " + set.name(set.reverse(ep.behaviour)));
            }
        }
        for (const auto& [key, es] : by_slot) {
            if (es.size() < 2) continue;
            std::string list;
            for (auto e : es) list += (list.empty() ? "" : ", ") + sam.edge(e).id;
            add_node(Severity::error, "duplicate-behaviour", v,
                std::to_string(es.size()) + " out-edges with behaviour " + set.name(key.second) +
                    " in heading slot " + std::to_string(key.first) + " (" + list + ")");
        }
    }
    return report;
}

}  // namespace sam
