// The browser editor's HTTP API, over real HTTP: the token guard, the page and its assets,
// load, edit, undo/redo, validate, suggest, save, stale-file refusal, bad requests and quit.
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>
#include <httplib.h>

#include "sam/edit/server.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "../io/test_util.hpp"

namespace sam::edit {
namespace {

using nlohmann::json;

class ServerTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir = test::scratch_dir(std::string("edit_server/") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        out = (dir / "out.graphml").string();
        SessionOptions o;
        o.map_name = "map.png";
        o.output = out;
        session = std::make_unique<Session>(cv::Mat(120, 160, CV_8UC3, cv::Scalar(250, 250, 250)), Sam{}, o);
        ServeOptions so;
        so.token = "t0k3n";
        server = std::make_unique<Server>(*session, so, [this](const std::string& m) { log.push_back(m); });
        server->bind();
        ASSERT_GT(server->port(), 0);
        thread = std::thread([this] { server->run(); });
        client = std::make_unique<httplib::Client>("127.0.0.1", server->port());
        client->set_default_headers({{"X-Sam-Token", "t0k3n"}});
        // listen_after_bind accepts once its loop runs: wait for the first answer.
        for (int i = 0; i < 100 && !client->Get("/editor.js"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    void TearDown() override {
        server->stop();
        if (thread.joinable()) thread.join();
    }
    json post(const std::string& path, const json& body, int expect = 200) {
        auto r = client->Post(path.c_str(), body.dump(), "application/json");
        EXPECT_TRUE(r) << path;
        if (!r) return {};
        EXPECT_EQ(r->status, expect) << path << ": " << r->body;
        return json::parse(r->body);
    }
    json get(const std::string& path, int expect = 200) {
        auto r = client->Get(path.c_str());
        EXPECT_TRUE(r) << path;
        if (!r) return {};
        EXPECT_EQ(r->status, expect) << path << ": " << r->body;
        return json::parse(r->body);
    }

    std::filesystem::path dir;
    std::string out;
    std::unique_ptr<Session> session;
    std::unique_ptr<Server> server;
    std::thread thread;
    std::unique_ptr<httplib::Client> client;
    std::vector<std::string> log;
};

TEST_F(ServerTest, TheTokenGuardsThePageAndTheApi) {
    EXPECT_EQ(server->url(), "http://127.0.0.1:" + std::to_string(server->port()) + "/?token=t0k3n");
    httplib::Client bare("127.0.0.1", server->port());
    EXPECT_EQ(bare.Get("/")->status, 403);
    EXPECT_EQ(bare.Get("/?token=wrong")->status, 403);
    EXPECT_EQ(bare.Get("/api/state")->status, 403);
    EXPECT_EQ(bare.Get("/api/map.png")->status, 403);
    EXPECT_EQ(bare.Post("/api/save", "{}", "application/json")->status, 403);
    EXPECT_FALSE(std::filesystem::exists(out));
    // The token in the query (the address printed) or the header.
    auto page = bare.Get("/?token=t0k3n");
    ASSERT_TRUE(page);
    EXPECT_EQ(page->status, 200);
    EXPECT_NE(page->body.find("editor.js"), std::string::npos);
    EXPECT_EQ(bare.Get("/api/map.png?token=t0k3n")->status, 200);
    // The page's script and style carry no data and need no token.
    auto js = bare.Get("/editor.js");
    ASSERT_TRUE(js);
    EXPECT_EQ(js->status, 200);
    EXPECT_NE(js->body.find("X-Sam-Token"), std::string::npos);
    EXPECT_EQ(bare.Get("/editor.css")->status, 200);
    EXPECT_EQ(random_token().size(), 32u);
    EXPECT_NE(random_token(), random_token());
}

TEST_F(ServerTest, LoadsEditsUndoesAndValidates) {
    json st = get("/api/state");
    EXPECT_EQ(st["map"]["width"], 160);
    EXPECT_EQ(st["revision"], 0);
    json r = post("/api/edit", {{"ops",
                                 {{{"op", "add-node"}, {"kind", "changepoint"}, {"x", 20}, {"y", 60}},
                                  {{"op", "add-node"}, {"kind", "changepoint"}, {"x", 120}, {"y", 60}},
                                  {{"op", "add-edge"}, {"src", "n0"}, {"dst", "n1"}, {"behaviour", "go-forward"}}}}});
    EXPECT_EQ(r["created"], json({"n0", "n1"}));
    EXPECT_EQ(r["state"]["edges"].size(), 2u);
    EXPECT_EQ(r["state"]["errors"], 0);
    EXPECT_TRUE(r["state"]["dirty"]);
    // The overlay follows the document.
    auto svg = client->Get("/api/overlay.svg");
    ASSERT_TRUE(svg);
    EXPECT_EQ(svg->status, 200);
    EXPECT_EQ(svg->get_header_value("Content-Type"), "image/svg+xml");
    EXPECT_EQ(svg->get_header_value("X-Sam-Revision"), "1");
    EXPECT_NE(svg->body.find("<line"), std::string::npos);
    // Suggest.
    json s = get("/api/suggest?src=n0&dst=n1");
    EXPECT_EQ(s["behaviour"], "go-forward");
    get("/api/suggest?src=n0", 400);
    get("/api/suggest?src=n0&dst=zz", 400);
    // Undo / redo.
    r = post("/api/undo", json::object());
    EXPECT_TRUE(r["done"]);
    EXPECT_TRUE(r["state"]["nodes"].empty());
    r = post("/api/undo", json::object());
    EXPECT_FALSE(r["done"]);
    r = post("/api/redo", json::object());
    EXPECT_EQ(r["state"]["nodes"].size(), 2u);
    // A destination with no edge out: the validator says so, naming the node.
    r = post("/api/edit", {{"ops", {{{"op", "add-node"}, {"kind", "destination"}, {"x", 70}, {"y", 100}}}}});
    bool named = false;
    for (const auto& i : r["state"]["issues"]) named = named || (i["code"] == "destination-out-degree" && i["nodes"] == json({"n2"}));
    EXPECT_TRUE(named) << r["state"]["issues"].dump();
}

TEST_F(ServerTest, RefusesBadRequests) {
    auto raw = client->Post("/api/edit", "{not json", "application/json");
    ASSERT_TRUE(raw);
    EXPECT_EQ(raw->status, 400);
    EXPECT_NE(json::parse(raw->body)["error"].get<std::string>().find("bad JSON"), std::string::npos);
    json e = post("/api/edit", {{"ops", {{{"op", "move"}, {"id", "ghost"}, {"x", 1}, {"y", 1}}}}}, 400);
    EXPECT_EQ(e["error"], "node 'ghost' does not exist");
    e = post("/api/edit", json::array({1, 2}), 400);
    EXPECT_FALSE(e["error"].get<std::string>().empty());
    post("/api/save", json::array(), 400);
    auto missing = client->Get("/api/nothing");
    ASSERT_TRUE(missing);
    EXPECT_EQ(missing->status, 404);
    EXPECT_EQ(json::parse(missing->body)["error"], "no such endpoint");
    EXPECT_EQ(get("/api/state")["revision"], 0);
}

TEST_F(ServerTest, SavesAndRefusesAStaleFile) {
    post("/api/edit", {{"ops",
                        {{{"op", "add-node"}, {"kind", "changepoint"}, {"x", 20}, {"y", 60}},
                         {{"op", "add-node"}, {"kind", "changepoint"}, {"x", 120}, {"y", 60}},
                         {{"op", "add-edge"}, {"src", "n0"}, {"dst", "n1"}, {"behaviour", "go-forward"}}}}});
    json r = post("/api/save", json::object());
    EXPECT_GT(r["bytes"], 0);
    EXPECT_FALSE(r["state"]["dirty"]);
    EXPECT_EQ(io::read_graphml(out).num_edges(), 2u);
    io::write_all(out, "edited elsewhere\n");
    post("/api/edit", {{"ops", {{{"op", "move"}, {"id", "n0"}, {"x", 30}, {"y", 60}}}}});
    r = post("/api/save", json::object(), 409);
    EXPECT_NE(r["error"].get<std::string>().find("changed on disk"), std::string::npos);
    EXPECT_EQ(io::read_all(out), "edited elsewhere\n");
    r = post("/api/save", {{"force", true}});
    EXPECT_EQ(io::read_graphml(out).node(0).x, 30);
    ASSERT_FALSE(log.empty());
    EXPECT_NE(log.back().find("saved"), std::string::npos);
}

TEST_F(ServerTest, QuitStopsTheServer) {
    json r = post("/api/quit", json::object());
    EXPECT_FALSE(r["dirty"]);
    thread.join();  // run() returns
    EXPECT_TRUE(server->quit_requested());
}

}  // namespace
}  // namespace sam::edit
