#include "sam/edit/server.hpp"

#include <atomic>
#include <cstdio>
#include <mutex>
#include <random>
#include <thread>

#include <httplib.h>

#include "assets.hpp"

namespace sam::edit {

namespace {

using nlohmann::json;

void send_json(httplib::Response& res, const json& body, int status = 200) {
    res.status = status;
    res.set_header("Cache-Control", "no-store");
    res.set_content(body.dump(), "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& message) { send_json(res, {{"error", message}}, status); }

// Compares without stopping at the first difference, so that the time taken says nothing
// about how much of a guessed token was right.
bool same_token(const std::string& a, const std::string& b) {
    if (a.size() != b.size()) return false;
    unsigned char diff = 0;
    for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
    return diff == 0;
}

json suggestion_json(const Sam& sam, const EdgeSuggestion& s) {
    json j = {{"slot", s.slot}, {"turn_deg", s.turn_deg}, {"basis", s.basis}};
    j["behaviour"] = sam.behaviours().contains(s.behaviour) ? json(sam.behaviours().name(s.behaviour)) : json(nullptr);
    return j;
}

}  // namespace

std::string random_token() {
    std::random_device rd;
    std::string t;
    char buf[9];
    for (int i = 0; i < 4; ++i) {
        std::snprintf(buf, sizeof buf, "%08x", static_cast<unsigned>(rd()));
        t += buf;
    }
    return t;
}

struct Server::Impl {
    Session& session;
    ServeOptions opt;
    std::function<void(const std::string&)> log;
    httplib::Server http;
    std::mutex mutex;  // the session is not thread-safe; httplib serves from a thread pool
    std::string map_png;  // the map as PNG, under the mutex
    int port = 0;
    std::atomic<bool> quit{false};
    std::thread stopper;  // POST /api/quit: stops the server once the reply has gone out

    Impl(Session& s, ServeOptions o, std::function<void(const std::string&)> l) : session(s), opt(std::move(o)), log(std::move(l)) {
        if (opt.token.empty()) opt.token = random_token();
        if (!log) log = [](const std::string&) {};
    }
    ~Impl() {
        if (stopper.joinable()) stopper.join();
    }

    bool authorised(const httplib::Request& req) const {
        const std::string t = req.has_header("X-Sam-Token") ? req.get_header_value("X-Sam-Token") : req.get_param_value("token");
        return same_token(t, opt.token);
    }

    // Runs f under the session lock; maps the session's errors to HTTP statuses.
    template <class F>
    void guarded(const httplib::Request& req, httplib::Response& res, F&& f) {
        if (!authorised(req)) return send_error(res, 403, "missing or wrong token: open the address sam-annotate printed");
        try {
            std::lock_guard<std::mutex> lock(mutex);
            f();
        } catch (const StaleFileError& e) {
            log(e.what());
            send_error(res, 409, e.what());
        } catch (const EditError& e) {
            send_error(res, 400, e.what());
        } catch (const json::exception& e) {
            send_error(res, 400, std::string("bad JSON: ") + e.what());
        } catch (const std::exception& e) {
            log(req.method + " " + req.path + ": " + e.what());
            send_error(res, 500, e.what());
        }
    }

    json parse_body(const httplib::Request& req) {
        if (req.body.empty()) return json::object();
        return json::parse(req.body);  // json::exception -> 400
    }

    void routes() {
        auto asset = [this](const char* path, const std::string_view& body, const char* type, bool needs_token) {
            http.Get(path, [this, body, type, needs_token](const httplib::Request& req, httplib::Response& res) {
                if (needs_token && !authorised(req)) {
                    res.status = 403;
                    res.set_content("sam-annotate edit: missing or wrong token; open the address sam-annotate printed.\n", "text/plain");
                    return;
                }
                res.set_header("Cache-Control", "no-store");
                res.set_content(std::string(body), type);
            });
        };
        asset("/", page::index_html, "text/html; charset=utf-8", true);
        asset("/editor.js", page::editor_js, "text/javascript; charset=utf-8", false);
        asset("/editor.css", page::editor_css, "text/css; charset=utf-8", false);

        http.Get("/api/state", [this](const httplib::Request& req, httplib::Response& res) {
            guarded(req, res, [&] { send_json(res, session.state()); });
        });
        http.Get("/api/map.png", [this](const httplib::Request& req, httplib::Response& res) {
            guarded(req, res, [&] {
                // The map never changes during a session: encoded once, on the first request
                // (a large plan takes a noticeable part of a second to encode).
                if (map_png.empty()) {
                    const auto png = session.map_png();
                    map_png.assign(png.begin(), png.end());
                }
                res.set_header("Cache-Control", "private, max-age=86400");
                res.set_content(map_png, "image/png");
            });
        });
        http.Get("/api/overlay.svg", [this](const httplib::Request& req, httplib::Response& res) {
            guarded(req, res, [&] {
                res.set_header("Cache-Control", "no-store");
                res.set_header("X-Sam-Revision", std::to_string(session.revision()));
                res.set_content(session.overlay_svg(), "image/svg+xml");
            });
        });
        http.Get("/api/suggest", [this](const httplib::Request& req, httplib::Response& res) {
            guarded(req, res, [&] {
                if (!req.has_param("src") || !req.has_param("dst")) throw EditError("suggest needs src and dst");
                send_json(res, suggestion_json(session.sam(), session.suggest(req.get_param_value("src"), req.get_param_value("dst"))));
            });
        });
        http.Post("/api/edit", [this](const httplib::Request& req, httplib::Response& res) {
            guarded(req, res, [&] {
                json out = session.apply(parse_body(req));
                out["state"] = session.state();
                send_json(res, out);
            });
        });
        http.Post("/api/undo", [this](const httplib::Request& req, httplib::Response& res) {
            guarded(req, res, [&] {
                const bool done = session.undo();
                send_json(res, {{"done", done}, {"state", session.state()}});
            });
        });
        http.Post("/api/redo", [this](const httplib::Request& req, httplib::Response& res) {
            guarded(req, res, [&] {
                const bool done = session.redo();
                send_json(res, {{"done", done}, {"state", session.state()}});
            });
        });
        http.Post("/api/save", [this](const httplib::Request& req, httplib::Response& res) {
            guarded(req, res, [&] {
                const json body = parse_body(req);
                if (!body.is_object()) throw EditError("the save request must be a JSON object");
                const auto force = body.value("force", false);
                const std::size_t bytes = session.save(force);
                log("saved " + session.options().output + " (" + std::to_string(session.sam().num_nodes()) + " nodes, " +
                    std::to_string(session.sam().num_edges()) + " edges)");
                send_json(res, {{"bytes", bytes}, {"state", session.state()}});
            });
        });
        http.Post("/api/quit", [this](const httplib::Request& req, httplib::Response& res) {
            guarded(req, res, [&] {
                send_json(res, {{"dirty", session.dirty()}});
                if (quit.exchange(true)) return;
                stopper = std::thread([this] {
                    std::this_thread::sleep_for(std::chrono::milliseconds(200));
                    http.stop();
                });
            });
        });
        http.set_error_handler([](const httplib::Request&, httplib::Response& res) {
            if (res.body.empty()) send_error(res, res.status, res.status == 404 ? "no such endpoint" : "request failed");
        });
        http.set_exception_handler([this](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
            std::string what = "internal error";
            try {
                std::rethrow_exception(ep);
            } catch (const std::exception& e) {
                what = e.what();
            } catch (...) {
            }
            log(req.method + " " + req.path + ": " + what);
            send_error(res, 500, what);
        });
        http.set_payload_max_length(64u << 20);
    }
};

Server::Server(Session& session, ServeOptions options, std::function<void(const std::string&)> log)
    : m(std::make_unique<Impl>(session, std::move(options), std::move(log))) {
    m->routes();
}

Server::~Server() = default;

void Server::bind() {
    if (m->opt.port < 0 || m->opt.port > 65535) throw UsageError("--port must be 0..65535");
    if (m->opt.port == 0) {
        m->port = m->http.bind_to_any_port(m->opt.host);
        if (m->port <= 0) throw IoError(m->opt.host + ": cannot bind a port (is the address one of this machine's?)");
    } else {
        if (!m->http.bind_to_port(m->opt.host, m->opt.port))
            throw IoError(m->opt.host + ":" + std::to_string(m->opt.port) + ": cannot bind (in use? another --port, or 0 for any)");
        m->port = m->opt.port;
    }
}

std::string Server::url() const {
    const std::string host = m->opt.host.find(':') != std::string::npos ? "[" + m->opt.host + "]" : m->opt.host;
    return "http://" + host + ":" + std::to_string(m->port) + "/?token=" + m->opt.token;
}

int Server::port() const { return m->port; }
const std::string& Server::token() const { return m->opt.token; }
void Server::run() { m->http.listen_after_bind(); }
void Server::stop() { m->http.stop(); }
bool Server::quit_requested() const { return m->quit; }

}  // namespace sam::edit
