#include "pipe_navigator.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "sam/error.hpp"
#include "sam/io/graphml.hpp"
#include "sam/nav/protocol.hpp"

namespace sam::navtool {

PipeNavigator::PipeNavigator(const std::string& exe, const Sam& sam, EdgeId start, const std::vector<NodeId>& goals,
                             const std::string& model, const std::string& localiser, double near_threshold)
    : m_sam(sam) {
    char tmpl[] = "/tmp/sam-nav-pipe-XXXXXX";
    if (!::mkdtemp(tmpl)) throw Error(std::string("cannot make a temporary folder: ") + std::strerror(errno));
    m_dir = tmpl;
    const std::string sam_path = m_dir + "/sam.graphml";
    io::write_graphml(sam, sam_path, true);

    std::vector<std::string> args{exe, "-q", "run", "--sam", sam_path, "--start-edge", sam.edge(start).id,
                                  "--goal", sam.node(goals.back()).id, "--model", model, "--localiser",
                                  localiser == "gln-heu" ? "gln-heu" : "sls", "--near-threshold",
                                  io::format_double(near_threshold), "--timeout", "30"};
    for (std::size_t i = 0; i + 1 < goals.size(); ++i) {
        args.push_back("--via");
        args.push_back(sam.node(goals[i]).id);
    }
    int in[2], out[2];
    if (::pipe(in) != 0 || ::pipe(out) != 0) throw Error(std::string("pipe: ") + std::strerror(errno));
    m_pid = ::fork();
    if (m_pid < 0) throw Error(std::string("fork: ") + std::strerror(errno));
    if (m_pid == 0) {
        ::dup2(in[0], STDIN_FILENO);
        ::dup2(out[1], STDOUT_FILENO);
        ::close(in[0]);
        ::close(in[1]);
        ::close(out[0]);
        ::close(out[1]);
        std::vector<char*> argv;
        for (auto& s : args) argv.push_back(s.data());
        argv.push_back(nullptr);
        ::execv(exe.c_str(), argv.data());
        std::_Exit(127);
    }
    ::close(in[0]);
    ::close(out[1]);
    m_to = in[1];
    m_from = ::fdopen(out[0], "r");
    // The first line is the plan.
    char* line = nullptr;
    std::size_t cap = 0;
    const bool ok = ::getline(&line, &cap, m_from) > 0;
    std::free(line);
    if (!ok) {
        close_child();
        throw Error("sam-nav run did not start (no plan line)");
    }
}

void PipeNavigator::close_child() {
    if (m_to >= 0) ::close(m_to);
    m_to = -1;
    if (m_from) std::fclose(m_from);
    m_from = nullptr;
    if (m_pid > 0) {
        int status = 0;
        ::waitpid(m_pid, &status, 0);
    }
    m_pid = -1;
}

PipeNavigator::~PipeNavigator() {
    close_child();
    std::error_code ec;
    if (!m_dir.empty()) std::filesystem::remove_all(m_dir, ec);
}

nav::Command PipeNavigator::exchange(const nav::Frame& frame) {
    const std::string bytes = nav::encode_frame_binary(frame);
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(m_to, bytes.data() + done, bytes.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            throw Error(std::string("writing a frame to sam-nav run: ") + std::strerror(errno));
        }
        done += static_cast<std::size_t>(n);
    }
    // Status lines until the one for this frame (a stop for silence carries an older time).
    char* line = nullptr;
    std::size_t cap = 0;
    for (;;) {
        if (::getline(&line, &cap, m_from) <= 0) {
            std::free(line);
            throw Error("sam-nav run ended before answering a frame");
        }
        const auto j = nlohmann::json::parse(line, nullptr, false);
        // A status line for silence may carry "t": null; it answers no frame.
        if (j.is_discarded() || !j.is_object() || j.value("type", "") != "status" || !j.contains("t") ||
            !j["t"].is_number() || j["t"].get<double>() != frame.t)
            continue;
        // SAM_NAV_PIPE_LOG=1 echoes the runtime's status lines to stderr (debugging episodes).
        if (std::getenv("SAM_NAV_PIPE_LOG")) std::fputs(line, stderr);
        std::free(line);
        const std::string c = j.value("command", "stop");
        if (c == "stop") return nav::Command::stop();
        const int b = m_sam.behaviours().index_of(c);
        if (b < 0) throw Error("sam-nav run answered an unknown behaviour '" + c + "'");
        return nav::Command::of(b);
    }
}

sim::Policy PipeNavigator::policy() {
    return [this](const nav::Frame& f, const sim::Truth&) { return exchange(f); };
}

}  // namespace sam::navtool
