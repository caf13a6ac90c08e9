// sam-nav run: the runtime on a robot. Depth frames in on stdin (JSON lines or binary frames,
// docs/nav-protocol.md), one status line (JSON) out per frame on stdout, flushed at once.
// It never stops on bad input: malformed, out-of-order or wrongly sized frames are reported on
// stderr and dropped, the last command holds, and without frames for --timeout seconds (wall
// clock, or between frame times) the command becomes stop.
#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "sam/cli/runner.hpp"
#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/nav/protocol.hpp"
#include "sam/nav/sls.hpp"

namespace sam::navtool {

namespace {

struct RunArgs {
    std::string sam_path;
    std::string goal;
    std::vector<std::string> via;
    std::string from, start_edge;
    std::string model;
    std::string localiser = "sls";
    std::string input = "-";
    double timeout = 1.0;
    double halt = 2.0;
    double near_threshold = 0.5;
};

void emit(const std::string& line) {
    std::cout << line << '\n' << std::flush;
}

int run_runtime(const RunArgs& a) {
    if (!(a.timeout > 0) || !std::isfinite(a.timeout)) throw UsageError("--timeout must be a positive number of seconds");
    if (!(a.halt >= 0) || !std::isfinite(a.halt)) throw UsageError("--halt-distance must be a non-negative number of metres");
    const std::string name = io::display_name(a.sam_path);
    const Sam sam = io::read_graphml(a.sam_path);
    io::require_finite_positions(sam, name);  // edge lengths and headings come from positions
    if (sam.num_edges() == 0) throw Error(name + ": the SAM has no edges: nothing to navigate on");
    std::vector<NodeId> goals;
    for (const auto& v : a.via) goals.push_back(node_by_id(sam, v, name));
    goals.push_back(node_by_id(sam, a.goal, name));

    std::optional<EdgeId> start;
    if (!a.start_edge.empty()) {
        for (auto e : sam.edges())
            if (sam.edge(e).id == a.start_edge) start = e;
        if (!start) throw Error(name + ": no edge '" + a.start_edge + "'");
    } else {
        const NodeId from = node_by_id(sam, a.from, name);
        // The robot stands at the start node facing its route: the route's first edge.
        auto plan = nav::plan_from_node(sam, from, goals.front());
        if (!plan || plan->edges.empty())
            throw Error(name + ": no route from " + a.from + " to " + sam.node(goals.front()).id);
        start = plan->edges.front();
    }

    const bool heuristic = a.localiser == "gln-heu";
    const std::string model = !a.model.empty() ? a.model : bundled_model(heuristic ? "gln_heu.gln" : "gln_sls_aug.gln");
    nav::GlnScorer scorer(nav::Gln::load(model));
    nav::NavigatorOptions no;
    no.switching = heuristic ? nav::Switching::heuristic : nav::Switching::proximity;
    no.destination_halt = a.halt;
    no.frame_timeout = a.timeout;
    no.near_threshold = a.near_threshold;
    if (!heuristic && !scorer.has_proximity())
        throw UsageError(io::display_name(model) + " has no changepoint-proximity head: use --localiser gln-heu");
    // Open the stream before the plan line goes out: an unreadable --input leaves stdout empty.
    const int fd = a.input == "-" ? STDIN_FILENO : ::open(a.input.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw IoError(a.input + ": cannot open: " + std::strerror(errno));
    struct stat st_in{};
    if (::fstat(fd, &st_in) == 0 && S_ISDIR(st_in.st_mode))
        throw IoError(a.input + ": is a directory, not a frame stream");
    nav::Navigator navigator(sam, scorer, no);
    navigator.start(*start, goals);
    {
        nlohmann::ordered_json j;
        j["type"] = "plan";
        j["edges"] = nlohmann::json::array();
        j["behaviours"] = nlohmann::json::array();
        for (auto e : navigator.plan()) {
            j["edges"].push_back(sam.edge(e).id);
            j["behaviours"].push_back(sam.behaviours().name(sam.edge(e).behaviour));
        }
        emit(j.dump());
    }

    nav::FrameDecoder decoder(scorer.columns(), a.input == "-" ? std::string("<stdin>") : a.input);
    double last_t = -INFINITY;
    bool held_stop = false;  // a stop already sent for the current silence
    std::string last_command = "stop";
    auto stop_line = [&](double t, const std::string& note) {
        nlohmann::ordered_json j;
        j["type"] = "status";
        j["t"] = t;
        j["command"] = "stop";
        j["note"] = note;
        emit(j.dump());
        cli::log(0, note);
        last_command = "stop";
    };
    auto process = [&](const nav::Frame& f) {
        if (f.t <= last_t) {
            cli::log(0, "frame at t=" + io::format_double(f.t) + " s is not after the last one (t=" +
                            io::format_double(last_t) + " s): dropped, last command held");
            return;
        }
        if (std::isfinite(last_t) && f.t - last_t > a.timeout && !held_stop)
            stop_line(f.t, "no frame for " + io::format_double(f.t - last_t) + " s: stopped until localised again");
        last_t = f.t;
        held_stop = false;
        const auto st = navigator.step(f);
        emit(nav::status_json(sam, st));
        if (!st.note.empty()) cli::log(1, st.note);
        if (st.replanned) cli::log(1, "t=" + io::format_double(f.t) + " s: left the plan, replanned");
        if (st.lost) cli::log(1, "t=" + io::format_double(f.t) + " s: localisation confidence lost: stopped");
    };
    auto report = [&] {
        for (const auto& w : decoder.take_warnings()) cli::log(0, w);
    };
    std::vector<char> chunk(1 << 16);
    const int timeout_ms = static_cast<int>(std::ceil(a.timeout * 1000));
    for (;;) {
        pollfd p{fd, POLLIN, 0};
        const int r = ::poll(&p, 1, timeout_ms);
        if (r < 0) {
            if (errno == EINTR) continue;
            throw IoError(std::string("poll on the frame input failed: ") + std::strerror(errno));
        }
        if (r == 0) {
            // Silence: the robot must not drive on an old command.
            if (!held_stop && !navigator.finished()) {
                stop_line(last_t, "no frame for " + io::format_double(a.timeout) + " s: stopped");
                held_stop = true;
            }
            continue;
        }
        const ssize_t n = ::read(fd, chunk.data(), chunk.size());
        if (n < 0) {
            if (errno == EINTR || errno == EAGAIN) continue;
            throw IoError(a.input + ": read failed: " + std::strerror(errno));
        }
        if (n == 0) break;
        decoder.feed(chunk.data(), static_cast<std::size_t>(n));
        while (auto f = decoder.next()) process(*f);
        report();
    }
    if (auto f = decoder.finish()) process(*f);
    report();
    if (fd != STDIN_FILENO) ::close(fd);
    cli::log(1, std::to_string(decoder.frames_decoded()) + " frames, " + std::to_string(decoder.frames_rejected()) +
                    " rejected" + (navigator.finished() ? ", arrived" : ", not arrived"));
    return cli::exit_ok;
}

}  // namespace

Body setup_run(CLI::App& app) {
    auto a = std::make_shared<RunArgs>();
    app.description(
        "The runtime on a robot. Reads depth frames from stdin (JSON lines or binary frames, see\n"
        "docs/nav-protocol.md) and writes one JSON status line per frame to stdout (command, edge pose,\n"
        "confidence, changepoint fired, replans, arrival), flushed at once. Bad frames are reported on\n"
        "stderr and dropped; without frames for --timeout s the command is stop; it stops when\n"
        "localisation confidence is lost. Exit 0 at the end of input, 1 when the SAM, goal or model is bad.");
    app.add_option("--sam", a->sam_path, "SAM GraphML")->required();
    app.add_option("--goal", a->goal, "Goal node id")->required();
    app.add_option("--via", a->via, "Waypoint node ids before the goal (repeat)");
    auto* from = app.add_option("--from", a->from, "Start node: the robot faces its route there");
    auto* edge = app.add_option("--start-edge", a->start_edge, "Start edge pose (edge id)");
    from->excludes(edge);
    app.add_option("--model", a->model, "GLN model file (default: the bundled one of --localiser)");
    app.add_option("--localiser", a->localiser,
                   "sls: the changepoint detector switches behaviours; gln-heu: GraphNav's heuristic (switch when the "
                   "best edge moves on)")
        ->check(CLI::IsMember({"sls", "gln-heu"}))
        ->capture_default_str();
    app.add_option("--input", a->input, "Frame stream ('-' = stdin)")->capture_default_str();
    app.add_option("--timeout", a->timeout, "Seconds without a frame after which the command is stop")
        ->capture_default_str();
    app.add_option("--halt-distance", a->halt, "Metres driven on the last edge before halting at a destination")
        ->capture_default_str();
    app.add_option("--near-threshold", a->near_threshold, "Changepoint detector threshold on the smoothed proximity")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    app.callback([a, from, edge] {
        if (from->count() == 0 && edge->count() == 0) throw CLI::ValidationError("give --from NODE or --start-edge EDGE");
    });
    return [a] { return run_runtime(*a); };
}

}  // namespace sam::navtool
