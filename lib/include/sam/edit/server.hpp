// The local web server of the browser editor (sam-annotate edit --serve): serves the page
// (plain HTML/JS/CSS embedded in the binary) and a small JSON API over one edit::Session.
// Binds to 127.0.0.1 unless told otherwise; every API call and the page itself need the
// random token printed in the URL. Paths come only from the command line, never from the page.
// docs/editor.md lists the endpoints.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "sam/edit/session.hpp"

namespace sam::edit {

struct ServeOptions {
    std::string host = "127.0.0.1";
    int port = 0;          // 0 = any free port
    std::string token;     // empty = a random one (32 hex digits)
};

// 32 hex digits from the system's random device.
std::string random_token();

class Server {
public:
    // log(message) reports requests that failed and saves (the tool sends it to stderr).
    Server(Session& session, ServeOptions options, std::function<void(const std::string&)> log = {});
    ~Server();
    Server(const Server&) = delete;
    Server& operator=(const Server&) = delete;

    // Binds the socket (port 0: any free one). Throws IoError naming host and port.
    void bind();
    // The address of the page, with the token: http://HOST:PORT/?token=T.
    std::string url() const;
    int port() const;
    const std::string& token() const;
    // Serves until stop() (from another thread, a signal watcher, or POST /api/quit).
    void run();
    void stop();
    // True after POST /api/quit asked the server to stop.
    bool quit_requested() const;

private:
    struct Impl;
    std::unique_ptr<Impl> m;
};

}  // namespace sam::edit
