// sam-annotate edit: scripted edits of a SAM (for fixing annotations from a Makefile).
#include <sstream>

#include "command.hpp"
#include "sam/cli/runner.hpp"
#include "sam/error.hpp"
#include "sam/graph/ops.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"

namespace sam::annotate {
namespace {

class EditCommand : public Command {
public:
    const char* name() const override { return "edit"; }
    const char* description() const override {
        return "Edit a SAM: remove/add/move nodes, remove/add/relabel edges, add missing reverse edges.\n"
               "Edits apply in this order: remove-edge, remove-node, add-node, move, set-kind, add-edge,\n"
               "set-behaviour, bidirectional. Node ids must not contain ':', '=' or ','.";
    }
    void setup(CLI::App& app) override {
        app.add_option("sam", m_input, "SAM GraphML ('-' = stdin)")->required();
        app.add_option("--remove-edge", m_remove_edge, "SRC:DST  remove the edge SRC -> DST");
        app.add_option("--remove-node", m_remove_node, "ID  remove a node and its edges");
        app.add_option("--add-node", m_add_node, "ID=KIND,X,Y  add a node (kind changepoint|destination)");
        app.add_option("--move", m_move, "ID=X,Y  move a node");
        app.add_option("--set-kind", m_set_kind, "ID=KIND  change a node's kind");
        app.add_option("--add-edge", m_add_edge, "SRC:DST=BEHAVIOUR[/SLOT]  add an edge (slot default: from geometry)");
        app.add_option("--set-behaviour", m_set_behaviour, "SRC:DST=BEHAVIOUR[/SLOT]  relabel an edge");
        app.add_flag("--bidirectional", m_bidirectional, "Add every missing reverse edge with the reversed behaviour");
        m_out.add(app, "Output GraphML");
    }
    int run() override {
        const std::string file = io::display_name(m_input);
        Sam sam = io::read_graphml(m_input);
        auto node = [&](const std::string& id) {
            const auto v = sam.find_node(id);
            if (!v) throw Error(file + ": node '" + id + "' does not exist");
            return *v;
        };
        auto split = [](const std::string& s, char c) -> std::pair<std::string, std::string> {
            const auto p = s.find(c);
            if (p == std::string::npos) throw UsageError("'" + s + "': expected '" + std::string(1, c) + "'");
            return {s.substr(0, p), s.substr(p + 1)};
        };
        auto edge = [&](const std::string& spec) {
            const auto [s, t] = split(spec, ':');
            const auto u = node(s), v = node(t);
            const auto e = sam.find_edge(u, v);
            if (!e) throw Error(file + ": edge " + s + " -> " + t + " does not exist");
            return *e;
        };
        auto numbers = [](const std::string& s) {
            std::vector<double> out;
            std::stringstream in(s);
            std::string tok;
            while (std::getline(in, tok, ',')) {
                try {
                    std::size_t used = 0;
                    out.push_back(std::stod(tok, &used));
                    if (used != tok.size()) throw std::invalid_argument(tok);
                } catch (const std::exception&) {
                    throw UsageError("'" + tok + "' is not a number");
                }
            }
            return out;
        };
        auto behaviour = [&](const std::string& spec, int& b, std::optional<int>& slot) {
            std::string name = spec;
            if (const auto p = spec.find('/'); p != std::string::npos) {
                name = spec.substr(0, p);
                const auto n = numbers(spec.substr(p + 1));
                if (n.size() != 1 || n[0] < 0 || n[0] != static_cast<int>(n[0])) throw UsageError("bad slot in '" + spec + "'");
                slot = static_cast<int>(n[0]);
            }
            b = sam.behaviours().index_of(name);
            if (b < 0) throw UsageError("'" + name + "' is not a behaviour (" + sam.behaviours().to_spec() + ")");
        };

        for (const auto& spec : m_remove_edge) boost::remove_edge(edge(spec), sam.graph());
        for (const auto& id : m_remove_node) {
            const auto v = node(id);
            sam = filter_nodes(sam, [&](NodeId w) { return w != v; });
        }
        for (const auto& spec : m_add_node) {
            const auto [id, rest] = split(spec, '=');
            const auto comma = rest.find(',');
            const auto kind = parse_node_kind(rest.substr(0, comma));
            if (!kind) throw UsageError("'" + spec + "': kind must be changepoint or destination");
            const auto xy = numbers(comma == std::string::npos ? "" : rest.substr(comma + 1));
            if (xy.size() != 2) throw UsageError("'" + spec + "': expected ID=KIND,X,Y");
            if (sam.find_node(id)) throw Error(file + ": node '" + id + "' exists already");
            sam.add_node(*kind, xy[0], xy[1], id);
        }
        for (const auto& spec : m_move) {
            const auto [id, rest] = split(spec, '=');
            const auto xy = numbers(rest);
            if (xy.size() != 2) throw UsageError("'" + spec + "': expected ID=X,Y");
            auto& n = sam.node(node(id));
            n.x = xy[0];
            n.y = xy[1];
        }
        for (const auto& spec : m_set_kind) {
            const auto [id, k] = split(spec, '=');
            const auto kind = parse_node_kind(k);
            if (!kind) throw UsageError("'" + spec + "': kind must be changepoint or destination");
            sam.node(node(id)).kind = *kind;
        }
        for (const auto& spec : m_add_edge) {
            const auto [ends, rest] = split(spec, '=');
            const auto [s, t] = split(ends, ':');
            const auto u = node(s), v = node(t);
            if (sam.find_edge(u, v)) throw Error(file + ": edge " + s + " -> " + t + " exists already");
            int b = 0;
            std::optional<int> slot;
            behaviour(rest, b, slot);
            sam.add_edge(u, v, b, slot ? *slot : slot_towards(sam, u, v, b));
        }
        for (const auto& spec : m_set_behaviour) {
            const auto [ends, rest] = split(spec, '=');
            const auto e = edge(ends);
            int b = 0;
            std::optional<int> slot;
            behaviour(rest, b, slot);
            sam.edge(e).behaviour = b;
            if (slot) sam.edge(e).slot = *slot;
        }
        if (m_bidirectional) cli::log(1, "added " + std::to_string(make_bidirectional(sam)) + " reverse edges");
        sam.props().provenance.tool = "sam-annotate edit";
        io::write_graphml(sam, m_out.output, m_out.overwrite);
        return cli::exit_ok;
    }

private:
    std::string m_input;
    std::vector<std::string> m_remove_edge, m_remove_node, m_add_node, m_move, m_set_kind, m_add_edge, m_set_behaviour;
    bool m_bidirectional = false;
    OutputOptions m_out;
};

}  // namespace

std::unique_ptr<Command> make_edit_command() { return std::make_unique<EditCommand>(); }

}  // namespace sam::annotate
