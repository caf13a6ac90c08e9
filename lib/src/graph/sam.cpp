#include "sam/graph/sam.hpp"

#include <set>
#include <sstream>
#include <stdexcept>

namespace sam {

const char* to_string(NodeKind kind) {
    return kind == NodeKind::destination ? "destination" : "changepoint";
}

std::optional<NodeKind> parse_node_kind(const std::string& text) {
    if (text == "changepoint") return NodeKind::changepoint;
    if (text == "destination" || text == "place") return NodeKind::destination;
    return std::nullopt;
}

BehaviourSet BehaviourSet::decision() {
    return BehaviourSet({"turn-left", "go-forward", "turn-right"}, {2, 1, 0});
}

BehaviourSet::BehaviourSet(std::vector<std::string> names, std::vector<int> reverse)
    : m_names(std::move(names)), m_reverse(std::move(reverse)) {
    if (m_names.size() != m_reverse.size())
        throw std::invalid_argument("behaviour set: names and reverses differ in number");
    std::set<std::string> seen;
    for (const auto& n : m_names) {
        if (n.empty()) throw std::invalid_argument("behaviour set: empty behaviour name");
        if (n.find_first_of(",:") != std::string::npos)
            throw std::invalid_argument("behaviour set: name '" + n + "' contains ',' or ':'");
        if (!seen.insert(n).second) throw std::invalid_argument("behaviour set: '" + n + "' repeats");
    }
    for (std::size_t i = 0; i < m_reverse.size(); ++i) {
        const int r = m_reverse[i];
        if (r < 0 || static_cast<std::size_t>(r) >= m_names.size() ||
            m_reverse[static_cast<std::size_t>(r)] != static_cast<int>(i))
            throw std::invalid_argument("behaviour set: reverse of '" + m_names[i] + "' is not an involution");
    }
}

int BehaviourSet::index_of(const std::string& name) const {
    for (std::size_t i = 0; i < m_names.size(); ++i)
        if (m_names[i] == name) return static_cast<int>(i);
    return -1;
}

int BehaviourSet::mirrored(int b) const {
    const std::string& n = name(b);
    auto swap_word = [&](const std::string& from, const std::string& to) -> int {
        const auto pos = n.find(from);
        if (pos == std::string::npos) return -2;
        std::string other = n;
        other.replace(pos, from.size(), to);
        return index_of(other);
    };
    int m = swap_word("left", "right");
    if (m == -2) m = swap_word("right", "left");
    return m >= 0 ? m : b;
}

std::string BehaviourSet::to_spec() const {
    std::ostringstream out;
    for (std::size_t i = 0; i < m_names.size(); ++i) {
        if (i) out << ',';
        out << m_names[i] << ':' << m_names[static_cast<std::size_t>(m_reverse[i])];
    }
    return out.str();
}

BehaviourSet BehaviourSet::from_spec(const std::string& spec) {
    std::vector<std::pair<std::string, std::string>> pairs;
    std::stringstream in(spec);
    std::string item;
    while (std::getline(in, item, ',')) {
        const auto colon = item.find(':');
        if (colon == std::string::npos)
            throw std::invalid_argument("behaviour set: '" + item + "' is not NAME:REVERSE");
        pairs.emplace_back(item.substr(0, colon), item.substr(colon + 1));
    }
    if (pairs.empty()) throw std::invalid_argument("behaviour set: empty specification");
    std::vector<std::string> names;
    for (const auto& p : pairs) names.push_back(p.first);
    std::vector<int> reverse;
    for (const auto& p : pairs) {
        int r = -1;
        for (std::size_t i = 0; i < names.size(); ++i)
            if (names[i] == p.second) r = static_cast<int>(i);
        if (r < 0) throw std::invalid_argument("behaviour set: reverse '" + p.second + "' is not a behaviour");
        reverse.push_back(r);
    }
    return BehaviourSet(std::move(names), std::move(reverse));
}

NodeId Sam::add_node(NodeProps props) {
    if (props.id.empty()) props.id = "n" + std::to_string(num_nodes());
    m_index_valid = false;
    return boost::add_vertex(std::move(props), m_g);
}

NodeId Sam::add_node(NodeKind kind, double x, double y, std::string id) {
    NodeProps p;
    p.id = std::move(id);
    p.kind = kind;
    p.x = x;
    p.y = y;
    return add_node(std::move(p));
}

EdgeId Sam::add_edge(NodeId src, NodeId dst, EdgeProps props) {
    if (props.id.empty()) props.id = "e" + std::to_string(num_edges());
    return boost::add_edge(src, dst, std::move(props), m_g).first;
}

EdgeId Sam::add_edge(NodeId src, NodeId dst, int behaviour, int slot, std::string id) {
    EdgeProps p;
    p.id = std::move(id);
    p.behaviour = behaviour;
    p.slot = slot;
    return add_edge(src, dst, std::move(p));
}

std::optional<NodeId> Sam::find_node(const std::string& id) const {
    if (!m_index_valid) {
        m_index.clear();
        for (auto v : boost::make_iterator_range(boost::vertices(m_g))) m_index.emplace(m_g[v].id, v);
        m_index_valid = true;
    }
    const auto it = m_index.find(id);
    if (it == m_index.end()) return std::nullopt;
    return it->second;
}

std::optional<EdgeId> Sam::find_edge(NodeId src, NodeId dst) const {
    for (auto e : boost::make_iterator_range(boost::out_edges(src, m_g)))
        if (boost::target(e, m_g) == dst) return e;
    return std::nullopt;
}

std::vector<NodeId> Sam::nodes() const {
    std::vector<NodeId> out;
    out.reserve(num_nodes());
    for (auto v : boost::make_iterator_range(boost::vertices(m_g))) out.push_back(v);
    return out;
}

std::vector<EdgeId> Sam::edges() const {
    std::vector<EdgeId> out;
    out.reserve(num_edges());
    for (auto v : boost::make_iterator_range(boost::vertices(m_g)))
        for (auto e : boost::make_iterator_range(boost::out_edges(v, m_g))) out.push_back(e);
    return out;
}

std::size_t Sam::count(NodeKind kind) const {
    std::size_t n = 0;
    for (auto v : boost::make_iterator_range(boost::vertices(m_g)))
        if (m_g[v].kind == kind) ++n;
    return n;
}

void clear_edges(Sam& sam) {
    for (auto v : sam.nodes()) boost::clear_out_edges(v, sam.graph());
}

Sam filter_nodes(const Sam& sam, const std::function<bool(NodeId)>& keep) {
    Sam out;
    out.props() = sam.props();
    std::vector<std::optional<NodeId>> map(sam.num_nodes());
    for (auto v : sam.nodes())
        if (keep(v)) map[v] = out.add_node(sam.node(v));
    for (auto e : sam.edges()) {
        const auto s = map[sam.source(e)], t = map[sam.target(e)];
        if (s && t) out.add_edge(*s, *t, sam.edge(e));
    }
    return out;
}

}  // namespace sam
