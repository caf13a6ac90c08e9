// sam-annotate edit: scripted edits of a SAM (for fixing annotations from a Makefile), or with
// --serve the browser editor over the map (docs/editor.md).
#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>

#include "command.hpp"
#include "map_page.hpp"
#include "sam/cli/runner.hpp"
#include "sam/edit/server.hpp"
#include "sam/edit/session.hpp"
#include "sam/error.hpp"
#include "sam/graph/ops.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"

namespace sam::annotate {
namespace {

class EditCommand : public Command {
public:
    const char* name() const override { return "edit"; }
    const char* description() const override {
        return "Edit a SAM: remove/add/move nodes, remove/add/relabel edges, add missing reverse edges.\n"
               "Edits apply in this order: remove-edge, remove-node, add-node, move, set-kind, add-edge,\n"
               "set-behaviour, bidirectional. Node ids must not contain ':', '=' or ','.\n"
               "With --serve: sam-annotate edit MAP [SAM] --serve -o OUT starts the browser editor over the map\n"
               "(from nothing, an annotation or a sam-read prediction), prints its address on stdout and serves\n"
               "until Ctrl-C or Quit; unsaved changes are then kept in OUT's stem + .unsaved.graphml (docs/editor.md).";
    }
    void setup(CLI::App& app) override {
        m_app = &app;
        app.add_option("inputs", m_inputs, "SAM GraphML ('-' = stdin); with --serve: MAP [SAM]")->required()->expected(1, 2);
        app.add_flag("--serve", m_serve, "Edit in the browser: serve the editor on a local port");
        app.add_option("--host", m_host, "With --serve: address to bind (other than 127.0.0.1 exposes the editor; the token still guards it)")
            ->capture_default_str();
        app.add_option("--port", m_port, "With --serve: port (0 = any free one)")->capture_default_str()->check(CLI::Range(0, 65535));
        app.add_option("--format", m_format, "With --serve: what Save writes, graphml or reference (the paper's JSON)")
            ->check(CLI::IsMember({"graphml", "reference"}))
            ->capture_default_str();
        app.add_option("--type", m_type, "With --serve and no SAM: the map type recorded (sketch, floorplan, satellite)")
            ->check(CLI::IsMember({"sketch", "floorplan", "satellite"}));
        app.add_option("--line-scale", m_line_scale, "With --serve: thicker (> 1) or thinner (< 1) lines, as sam-annotate draw")
            ->check(CLI::Range(0.05, 10.0))
            ->capture_default_str();
        m_page.add(app, "With --serve: ");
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
        if (m_serve) return serve();
        if (m_inputs.size() != 1) throw UsageError("edit takes one SAM (MAP [SAM] only with --serve)");
        for (const auto* o : {"--host", "--port", "--format", "--type", "--line-scale", "--page", "--dpi"})
            if (m_app->count(o) > 0) throw UsageError(std::string(o) + " needs --serve");
        m_input = m_inputs[0];
        m_out.check();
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
                    if (used != tok.size() || !std::isfinite(out.back())) throw std::invalid_argument(tok);
                } catch (const std::exception&) {
                    throw UsageError("'" + tok + "' is not a finite number");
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
            if (id.empty() || id.find_first_of(":=,") != std::string::npos)
                throw UsageError("'" + spec + "': a node id must be non-empty, without ':', '=' or ','");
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
            if (u == v) throw UsageError("'" + spec + "': an edge must join two different nodes");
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
        // A NaN or infinite position read from the input and not moved is not written on (the
        // validator rejects it); --move can mend it in the same run.
        io::require_finite_positions(sam, file);
        io::write_graphml(sam, m_out.output, m_out.overwrite);
        return cli::exit_ok;
    }

private:
    int serve();

    CLI::App* m_app = nullptr;
    std::vector<std::string> m_inputs;
    bool m_serve = false;
    std::string m_host = "127.0.0.1", m_format = "graphml", m_type;
    int m_port = 0;
    double m_line_scale = 1.0;
    MapPageOptions m_page;
    std::string m_input;
    std::vector<std::string> m_remove_edge, m_remove_node, m_add_node, m_move, m_set_kind, m_add_edge, m_set_behaviour;
    bool m_bidirectional = false;
    OutputOptions m_out;
};

// Set by the signal handler, read by the watcher thread: a lock-free atomic, which is both
// async-signal-safe and race-free across threads (a volatile sig_atomic_t is only the former).
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

// Where unsaved work goes when the editor stops: OUT's stem + ".unsaved.graphml" beside it.
std::string unsaved_path(const std::string& output) {
    const std::filesystem::path p(output);
    return (p.parent_path() / (p.stem().string() + ".unsaved.graphml")).string();
}

int EditCommand::serve() {
    if (!m_add_node.empty() || !m_remove_node.empty() || !m_remove_edge.empty() || !m_move.empty() || !m_set_kind.empty() ||
        !m_add_edge.empty() || !m_set_behaviour.empty() || m_bidirectional)
        throw UsageError("--serve edits in the browser; the scripted edit options need a run without it");
    if (m_out.output == "-") throw UsageError("--serve needs -o OUT.graphml: the editor saves to a file, not to stdout");
    const std::string map_path = m_inputs[0];
    if (map_path == "-") throw UsageError("--serve needs the map as a file, not '-'");
    Sam start;
    bool same_file = false;
    if (m_inputs.size() == 2) {
        if (m_inputs[1] == "-") throw UsageError("--serve needs the SAM as a file, not '-'");
        if (!m_type.empty()) throw UsageError("--type is for starting from nothing; the SAM records its map type");
        start = io::read_graphml(m_inputs[1]);
        std::error_code ec;
        same_file = std::filesystem::equivalent(m_inputs[1], m_out.output, ec);
    } else {
        start.props().map_type = m_type;
    }
    edit::SessionOptions so;
    so.map_name = map_path;
    so.output = m_out.output;
    so.format = m_format == "reference" ? edit::SaveFormat::reference : edit::SaveFormat::graphml;
    so.overwrite = m_out.overwrite || same_file;
    so.start_is_output = same_file;
    so.line_scale = m_line_scale;
    cli::require_new_output(so.output, so.overwrite);  // before the map is read (the session checks again)
    cv::Mat map = read_map_page_for(map_path, m_inputs.size() == 2 ? &start : nullptr, m_page);
    std::unique_ptr<edit::Session> session;
    try {
        session = std::make_unique<edit::Session>(std::move(map), std::move(start), so);
    } catch (const edit::EditError& e) {
        // Start-up faults are the command line's: a size mismatch names the files.
        throw Error(e.what());
    }

    // A signal only sets a flag; a watcher thread sees it and stops the server, and the main
    // thread then keeps any unsaved work. The main thread and the server's pool block these
    // signals while serving, so they land in the watcher: a handler that has to interrupt the
    // main thread's accept() may wait for the next connection (ThreadSanitizer's runtime does).
    g_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = [](int sig) { g_signal.store(sig, std::memory_order_relaxed); };
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);

    edit::ServeOptions opt;
    opt.host = m_host;
    opt.port = m_port;
    edit::Server server(*session, opt, [](const std::string& m) { cli::log(0, m); });
    server.bind();
    std::cout << server.url() << std::endl;
    cli::log(0, "editing " + map_path + (m_inputs.size() == 2 ? " with " + m_inputs[1] : std::string(" from nothing")) +
                    "; Save writes " + m_out.output + ". Open the address above; Ctrl-C (or Quit) stops.");
    std::atomic<bool> done{false};
    std::thread watcher([&] {
        while (!done) {
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
            if (const int sig = g_signal; sig != 0) {
                cli::log(0, std::string("stopping (") + (sig == SIGINT ? "interrupt" : sig == SIGTERM ? "terminate" : "hang-up") + ")");
                server.stop();
                break;
            }
        }
    });
    sigset_t stops, before;
    sigemptyset(&stops);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&stops, sig);
    pthread_sigmask(SIG_BLOCK, &stops, &before);  // before run(): its pool threads inherit the mask
    server.run();
    pthread_sigmask(SIG_SETMASK, &before, nullptr);
    done = true;
    watcher.join();
    if (session->dirty()) {
        const std::string keep = unsaved_path(m_out.output);
        Sam out = session->sam();
        out.props().provenance.tool = "sam-annotate edit --serve (unsaved)";
        io::write_graphml(out, keep, true);
        cli::log(0, "unsaved changes kept in " + keep + "; resume with: sam-annotate edit " + map_path + " " + keep +
                        " --serve -o " + m_out.output + " --overwrite");
    }
    return cli::exit_ok;
}

}  // namespace

std::unique_ptr<Command> make_edit_command() { return std::make_unique<EditCommand>(); }

}  // namespace sam::annotate
