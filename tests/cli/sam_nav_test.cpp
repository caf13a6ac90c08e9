// CLI tests of sam-nav plan / run / sim, running the built binary: help and exit codes, plans
// as text and JSON, the runtime's fault behaviour (garbage, truncated frames, frame gaps,
// wall-clock silence, an empty SAM, a missing goal: stdout stays JSON lines, one status line per
// good frame), and the simulator in-process against the same runtime driven through pipes.
#include <chrono>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../io/test_util.hpp"
#include "sam/io/graphml.hpp"
#include "sam/nav/gln.hpp"
#include "sam/nav/protocol.hpp"
#include "tool_runner.hpp"

namespace sam {
namespace {

namespace fs = std::filesystem;
using test::run_tool;
using test::ToolResult;

constexpr int L = 0, F = 1, R = 2;

// The T junction of tests/nav/planner_test.cpp: corridor W - w - e - E, arm s - S south of
// it; W, E, S destinations. Edge ids are the two node ids ("Ww").
Sam junction() {
    Sam sam;
    std::map<std::string, NodeId> n;
    auto node = [&](const std::string& id, NodeKind k, double x, double y) { n[id] = sam.add_node(k, x, y, id); };
    auto edge = [&](const std::string& a, const std::string& b, int beh, int slot) {
        sam.add_edge(n[a], n[b], beh, slot, a + b);
    };
    node("W", NodeKind::destination, 0, 100);
    node("w", NodeKind::changepoint, 80, 100);
    node("e", NodeKind::changepoint, 120, 100);
    node("E", NodeKind::destination, 200, 100);
    node("s", NodeKind::changepoint, 100, 120);
    node("S", NodeKind::destination, 100, 200);
    node("lone", NodeKind::destination, 500, 500);  // no edges: unreachable
    edge("W", "w", F, 0);
    edge("w", "W", F, 1);
    edge("E", "e", F, 0);
    edge("e", "E", F, 0);
    edge("S", "s", F, 0);
    edge("s", "S", F, 0);
    edge("w", "e", F, 0);
    edge("w", "s", R, 0);
    edge("e", "w", F, 1);
    edge("e", "s", L, 1);
    edge("s", "w", L, 1);
    edge("s", "e", R, 1);
    return sam;
}

struct Files {
    fs::path dir, sam, empty_sam, model;
    std::string model_note;
};

// Scratch files shared by the tests (made once per process).
const Files& files() {
    static const Files f = [] {
        Files f;
        f.dir = test::scratch_dir("sam_nav_cli_" + std::to_string(::getpid()));
        f.sam = f.dir / "junction.graphml";
        io::write_graphml(junction(), f.sam.string(), true);
        Sam empty;
        empty.add_node(NodeKind::destination, 0, 0, "A");
        empty.add_node(NodeKind::destination, 10, 0, "B");
        f.empty_sam = f.dir / "empty.graphml";
        io::write_graphml(empty, f.empty_sam.string(), true);
        // The runtime's fault handling does not depend on the weights: without the bundled
        // model, a GLN of the default architecture with random weights stands in.
        const fs::path bundled = fs::path(test::source_dir) / "models" / "gln_sls_aug.gln";
        if (fs::exists(bundled)) {
            f.model = bundled;
            f.model_note = "bundled model";
        } else {
            nav::GlnArchitecture arch;  // 10 frames x 192 columns, proximity head
            std::mt19937 rng(7);
            std::normal_distribution<float> n(0.0f, 0.2f);
            auto tensors = nav::gln_layout(arch);
            for (auto& t : tensors) {
                t.data.resize(t.numel());
                for (auto& v : t.data) v = n(rng);
            }
            f.model = f.dir / "random.gln";
            test::write_text(f.model, nav::gln_serialize({{"note", "random weights, sam_nav_cli_test"}}, arch, tensors));
            f.model_note = "random-weight model (no bundled gln_sls_aug.gln)";
        }
        return f;
    }();
    return f;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// JSON frames: 192 columns of 2 m at 5 Hz from t0, driving 0.1 m a frame.
std::string frames(int count, double t0 = 0.0, int columns = 192) {
    std::string s;
    for (int i = 0; i < count; ++i) {
        nav::Frame f;
        f.t = t0 + 0.2 * i;
        f.depth.assign(static_cast<std::size_t>(columns), 2.0f);
        f.odom_distance = f.t * 0.5;
        s += nav::encode_frame_json(f);
    }
    return s;
}

// Every stdout line parsed as JSON (a test failure for any that is not), in order.
std::vector<nlohmann::json> lines(const std::string& out) {
    std::vector<nlohmann::json> v;
    std::size_t start = 0;
    while (start < out.size()) {
        auto nl = out.find('\n', start);
        EXPECT_NE(nl, std::string::npos) << "last stdout line without newline";
        if (nl == std::string::npos) nl = out.size();
        const std::string line = out.substr(start, nl - start);
        const auto j = nlohmann::json::parse(line, nullptr, false);
        EXPECT_FALSE(j.is_discarded()) << "not JSON: " << line;
        EXPECT_TRUE(j.is_object()) << line;
        v.push_back(j);
        start = nl + 1;
    }
    return v;
}

std::vector<nlohmann::json> statuses(const std::vector<nlohmann::json>& all) {
    std::vector<nlohmann::json> v;
    for (const auto& j : all)
        if (j.value("type", "") == "status") v.push_back(j);
    return v;
}

// Status lines of a frame (not the stop lines the runtime adds for silence).
std::size_t frame_statuses(const std::vector<nlohmann::json>& all) {
    std::size_t n = 0;
    for (const auto& j : all)
        if (j.value("type", "") == "status" && j.contains("edge")) ++n;
    return n;
}

std::string run_args(const std::string& extra = {}) {
    return "run --sam " + q(files().sam) + " --from W --goal S --model " + q(files().model) + " " + extra;
}

// `sam-nav run` on these bytes: rc 0, a plan line first, every line JSON.
std::vector<nlohmann::json> run_ok(const std::string& input, ToolResult* result = nullptr, const std::string& extra = {}) {
    const auto r = run_tool("sam-nav", run_args(extra), input, "sam_nav_run");
    EXPECT_EQ(r.rc, 0) << r.err;
    auto all = lines(r.out);
    EXPECT_FALSE(all.empty());
    if (!all.empty()) {
        EXPECT_EQ(all[0].value("type", ""), "plan") << all[0].dump();
        EXPECT_EQ(all[0]["behaviours"], nlohmann::json({"go-forward", "turn-right", "go-forward"}));
    }
    if (result) *result = r;
    return all;
}

TEST(SamNavCli, HelpAndUsageErrors) {
    auto r = run_tool("sam-nav", "--help");
    EXPECT_EQ(r.rc, 0);
    for (const char* sub : {"plan", "run", "sim"}) EXPECT_NE(r.out.find(sub), std::string::npos) << sub;
    for (const char* sub : {"plan", "run", "sim"}) {
        r = run_tool("sam-nav", std::string(sub) + " --help");
        EXPECT_EQ(r.rc, 0) << sub;
        EXPECT_NE(r.out.find("Examples"), std::string::npos) << sub;
    }
    EXPECT_EQ(run_tool("sam-nav", "--version").rc, 0);
    r = run_tool("sam-nav", "");
    EXPECT_EQ(r.rc, 2);
    EXPECT_TRUE(r.out.empty());
    EXPECT_EQ(run_tool("sam-nav", "fly").rc, 2);
    const std::string sam = q(files().sam);
    EXPECT_EQ(run_tool("sam-nav", "plan " + sam + " --from W").rc, 2);               // no --to
    EXPECT_EQ(run_tool("sam-nav", "plan --from W --to S").rc, 2);                    // no SAM
    EXPECT_EQ(run_tool("sam-nav", "plan " + sam + " --from W --to S --weight x").rc, 2);
    r = run_tool("sam-nav", "run --sam " + sam + " --goal S");                       // no start
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("--from"), std::string::npos) << r.err;
    EXPECT_EQ(run_tool("sam-nav", "run --sam " + sam + " --from W").rc, 2);          // no goal
    EXPECT_EQ(run_tool("sam-nav", "run --sam " + sam + " --from W --start-edge Ww --goal S").rc, 2);
    EXPECT_EQ(run_tool("sam-nav", run_args("--timeout 0")).rc, 2);
    EXPECT_EQ(run_tool("sam-nav", run_args("--near-threshold 2")).rc, 2);
    EXPECT_EQ(run_tool("sam-nav", "sim --localiser moon").rc, 2);
    EXPECT_EQ(run_tool("sam-nav", "sim --localiser oracle --pipe").rc, 2);
}

TEST(SamNavCli, PlanAsTextAndJson) {
    const std::string sam = q(files().sam);
    auto r = run_tool("sam-nav", "plan " + sam + " --from W --to S");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    EXPECT_EQ(r.out, "go-forward\tW\tw\tWw\nturn-right\tw\ts\tws\ngo-forward\ts\tS\tsS\n");

    r = run_tool("sam-nav", "plan " + sam + " --from W --to S --json");
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["from"], "W");
    EXPECT_EQ(j["to"], "S");
    EXPECT_EQ(j["weight"], "length");
    EXPECT_GT(j["cost"].get<double>(), 0.0);
    ASSERT_EQ(j["steps"].size(), 3u);
    EXPECT_EQ(j["steps"][1]["edge"], "ws");
    EXPECT_EQ(j["steps"][1]["behaviour"], "turn-right");
    EXPECT_EQ(j["steps"][1]["slot"], 0);

    // Waypoints: on to room E, turn round there, back west and left into s.
    r = run_tool("sam-nav", "plan " + sam + " --from W --via E --to S --weight hops --json");
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto v = nlohmann::json::parse(r.out);
    std::string route;
    for (const auto& s : v["steps"]) route += s["edge"].get<std::string>() + " ";
    EXPECT_EQ(route, "Ww we eE Ee es sS ");
    EXPECT_DOUBLE_EQ(v["cost"].get<double>(), 6.0);

    // The SAM on stdin.
    r = run_tool("sam-nav", "plan - --from E --to W", test::slurp(files().sam));
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(r.out, "go-forward\tE\te\tEe\ngo-forward\te\tw\tew\ngo-forward\tw\tW\twW\n");
}

TEST(SamNavCli, PlanErrorsExitOne) {
    const std::string sam = q(files().sam);
    auto r = run_tool("sam-nav", "plan " + sam + " --from W --to nowhere");
    EXPECT_EQ(r.rc, 1);
    EXPECT_TRUE(r.out.empty());
    EXPECT_NE(r.err.find(files().sam.string() + ": no node 'nowhere'"), std::string::npos) << r.err;
    r = run_tool("sam-nav", "plan " + sam + " --from W --to lone");
    EXPECT_EQ(r.rc, 1);
    EXPECT_TRUE(r.out.empty());
    EXPECT_NE(r.err.find("no route from W to lone"), std::string::npos) << r.err;
    r = run_tool("sam-nav", "plan " + q(files().dir / "missing.graphml") + " --from W --to S");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("missing.graphml"), std::string::npos) << r.err;
}

TEST(SamNavCli, RunOneStatusLinePerFrame) {
    SCOPED_TRACE(files().model_note);
    ToolResult r;
    const auto all = run_ok(frames(20), &r);
    const auto st = statuses(all);
    ASSERT_EQ(st.size(), 20u) << r.out;
    for (std::size_t i = 0; i < st.size(); ++i) {
        EXPECT_DOUBLE_EQ(st[i]["t"].get<double>(), 0.2 * static_cast<double>(i));
        for (const char* key : {"command", "edge", "confidence", "near", "changepoint", "replanned", "arrived", "lost",
                                "plan_index"})
            EXPECT_TRUE(st[i].contains(key)) << key << " in " << st[i].dump();
    }
    // Binary frames give the same answers as JSON frames.
    std::string binary;
    for (int i = 0; i < 20; ++i) {
        nav::Frame f;
        f.t = 0.2 * i;
        f.depth.assign(192, 2.0f);
        f.odom_distance = f.t * 0.5;
        binary += nav::encode_frame_binary(f);
    }
    ToolResult rb;
    const auto b = run_ok(binary, &rb);
    EXPECT_EQ(rb.out, r.out);
}

TEST(SamNavCli, RunSurvivesGarbageLines) {
    const std::string input = frames(3) + "garbage, not a frame\n" + "{\"t\": 0.7, \"depth\": [1, 2]}\n" + "{broken\n" +
                              frames(3, 0.8) + "\x01\x02\x03 binary junk\n" + frames(2, 1.6);
    ToolResult r;
    const auto all = run_ok(input, &r);
    EXPECT_EQ(statuses(all).size(), 8u) << r.out;
    EXPECT_EQ(frame_statuses(all), 8u);
    EXPECT_NE(r.err.find("<stdin>: line 4: not a JSON frame"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("line 5: depth has 2 columns, expected 192"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("line 6: not a JSON frame"), std::string::npos) << r.err;
    // Frames out of time order are dropped too.
    const auto back = run_ok(frames(3) + frames(1, 0.1) + frames(2, 0.6), &r);
    EXPECT_EQ(statuses(back).size(), 5u);
    EXPECT_NE(r.err.find("not after the last one"), std::string::npos) << r.err;
}

TEST(SamNavCli, RunSurvivesATruncatedBinaryFrame) {
    nav::Frame f;
    f.t = 5.0;
    f.depth.assign(192, 2.0f);
    const std::string cut = nav::encode_frame_binary(f).substr(0, 300);
    ToolResult r;
    const auto all = run_ok(frames(4) + cut, &r);
    EXPECT_EQ(statuses(all).size(), 4u) << r.out;
    EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
    // A damaged binary frame in the middle: dropped, the rest goes on.
    std::string bad = nav::encode_frame_binary(f);
    bad[100] = static_cast<char>(bad[100] ^ 0x40);
    const auto mid = run_ok(frames(2) + bad + frames(2, 0.4), &r);
    EXPECT_EQ(statuses(mid).size(), 4u) << r.out;
    EXPECT_NE(r.err.find("checksum"), std::string::npos) << r.err;
}

TEST(SamNavCli, RunStopsAfterAGapInFrames) {
    ToolResult r;
    const auto all = run_ok(frames(5) + frames(5, 10.8), &r);  // 0 .. 0.8, then 10.8 .. 11.6
    const auto st = statuses(all);
    ASSERT_EQ(st.size(), 11u) << r.out;  // 10 frames + one stop for the gap
    EXPECT_EQ(frame_statuses(all), 10u);
    // The stop comes before the gapped frame's own status line.
    EXPECT_EQ(st[5]["command"], "stop");
    EXPECT_DOUBLE_EQ(st[5]["t"].get<double>(), 10.8);
    EXPECT_NE(st[5].value("note", "").find("no frame for 10"), std::string::npos) << st[5].dump();
    EXPECT_DOUBLE_EQ(st[6]["t"].get<double>(), 10.8);
    EXPECT_NE(st[6].value("note", "").find("history reset"), std::string::npos) << st[6].dump();
    EXPECT_NE(r.err.find("no frame for 10"), std::string::npos) << r.err;
}

TEST(SamNavCli, RunStopsOnWallClockSilence) {
    // Frames, silence (--timeout 0.3), more frames: one stop line in between, carrying the last
    // frame's time. Event-based, so that no load (a busy machine, a sanitizer build) can change
    // the verdict: the silence starts once sam-nav has answered the first three frames, and the
    // next frames are sent once its stop line is out (or after 60 s without one: then the
    // feature is broken and the count below fails). A stop before the first frame (t null) or
    // after the last one is a true silence too (the writer not yet started, or descheduled
    // before it closed the pipe): documented behaviour, set aside before the count.
    const auto dir = test::scratch_dir("sam_nav_silence_" + std::to_string(::getpid()));
    test::write_text(dir / "a.jsonl", frames(3));
    test::write_text(dir / "b.jsonl", frames(3, 0.6));
    const std::string out_file = q(dir / "out");
    auto wait_for = [&](const std::string& count_cmd, int at_least) {
        return "i=0; while [ \"$(" + count_cmd + " " + out_file + ")\" -lt " + std::to_string(at_least) +
               " ] && [ $i -lt 1200 ]; do sleep 0.05; i=$((i+1)); done; ";
    };
    const std::string answered = wait_for("grep -c '\"edge\"'", 3);
    const std::string stopped = wait_for("grep -c 'no frame for 0.3 s: stopped\"'", 1);
    test::write_text(dir / "out", "");
    const std::string cmd = "(cat " + q(dir / "a.jsonl") + "; " + answered + stopped + "exec cat " + q(dir / "b.jsonl") +
                            ") | " + test::tool_path("sam-nav") + " " + run_args("--timeout 0.3") + " >" + out_file +
                            " 2>" + q(dir / "err");
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
    const std::string out = test::slurp(dir / "out"), err = test::slurp(dir / "err");
    auto st = statuses(lines(out));
    auto silence = [](const nlohmann::json& j) {
        return j.value("command", "") == "stop" && !j.contains("edge") &&
               j.value("note", "") == "no frame for 0.3 s: stopped";
    };
    while (!st.empty() && silence(st.front()) && st.front()["t"].is_null()) st.erase(st.begin());
    while (st.size() > 1 && silence(st.back()) && st.back()["t"] == st[st.size() - 2]["t"]) st.pop_back();
    ASSERT_EQ(st.size(), 7u) << out << err;
    for (std::size_t i : {0u, 1u, 2u, 4u, 5u, 6u}) EXPECT_TRUE(st[i].contains("edge")) << st[i].dump();
    EXPECT_TRUE(silence(st[3])) << st[3].dump();
    EXPECT_DOUBLE_EQ(st[3]["t"].get<double>(), 0.4);
    EXPECT_DOUBLE_EQ(st[4]["t"].get<double>(), 0.6);
}

TEST(SamNavCli, RunRejectsAnEmptySamAndAMissingGoal) {
    auto r = run_tool("sam-nav", "run --sam " + q(files().empty_sam) + " --from A --goal B --model " + q(files().model),
                      frames(3));
    EXPECT_EQ(r.rc, 1);
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_NE(r.err.find("empty.graphml: the SAM has no edges"), std::string::npos) << r.err;

    r = run_tool("sam-nav", "run --sam " + q(files().sam) + " --from W --goal nowhere --model " + q(files().model),
                 frames(3));
    EXPECT_EQ(r.rc, 1);
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_NE(r.err.find("junction.graphml: no node 'nowhere'"), std::string::npos) << r.err;

    r = run_tool("sam-nav", "run --sam " + q(files().sam) + " --start-edge nope --goal S --model " + q(files().model));
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("no edge 'nope'"), std::string::npos) << r.err;
    r = run_tool("sam-nav", "run --sam " + q(files().sam) + " --from W --goal lone --model " + q(files().model));
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("no route from W to lone"), std::string::npos) << r.err;
    r = run_tool("sam-nav", "run --sam " + q(files().sam) + " --from W --goal S --model " + q(files().dir / "no.gln"));
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("no.gln"), std::string::npos) << r.err;
}

TEST(SamNavCli, SimOracleNeedsNoModelAndIsDeterministic) {
    const std::string args = "sim --localiser oracle --episodes 3 --json";
    const auto a = run_tool("sam-nav", args);
    ASSERT_EQ(a.rc, 0) << a.err;
    const auto j = nlohmann::json::parse(a.out);
    EXPECT_EQ(j["episodes"], 3);
    EXPECT_TRUE(j["model"].is_null());
    EXPECT_GE(j["sr_nav"].get<double>(), 0.0);
    EXPECT_LE(j["sr_nav"].get<double>(), 1.0);
    EXPECT_EQ(j["runs"].size(), 3u);
    const auto b = run_tool("sam-nav", args);
    EXPECT_EQ(b.out, a.out);
}

// sam-nav sim in-process and through `sam-nav run` over pipes: the same figures and runs.
void expect_pipe_matches(const std::string& args) {
    const auto in = run_tool("sam-nav", args);
    ASSERT_EQ(in.rc, 0) << in.err;
    const auto piped = run_tool("sam-nav", args + " --pipe");
    ASSERT_EQ(piped.rc, 0) << piped.err;
    const auto a = nlohmann::json::parse(in.out), b = nlohmann::json::parse(piped.out);
    EXPECT_EQ(a["episodes"], 2);
    for (const char* key : {"episodes", "sr_hl", "pc_hl", "sr_nav", "pc_nav", "runs"}) EXPECT_EQ(a[key], b[key]) << key;
    EXPECT_EQ(in.out, piped.out);
}

TEST(SamNavCli, SimThroughPipesMatchesInProcess) {
    const fs::path bundled = fs::path(test::source_dir) / "models" / "gln_sls_aug.gln";
    if (!fs::exists(bundled)) GTEST_SKIP() << "no bundled model at " << bundled;
    expect_pipe_matches("sim --seed 200000 --episodes 2 --difficulty easy --localiser sls-aug --json");
}

TEST(SamNavCli, SimThroughPipesMatchesInProcessWithAnyModel) {
    // The same check with the random-weight model: the protocol, not the weights, is under test.
    if (files().model_note == "bundled model") GTEST_SKIP() << "covered with the bundled model";
    expect_pipe_matches("sim --seed 200000 --episodes 2 --difficulty easy --localiser sls-aug --json --model " +
                        q(files().model));
}

}  // namespace
}  // namespace sam
