// sam-read --stage nodes as a pipeline tool: file or stdin in, GraphML out, exit codes.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <csignal>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <opencv2/imgproc.hpp>

#include <nlohmann/json.hpp>

#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"
#include "sam/nodes/node_model.hpp"
#include "sam_test_paths.hpp"

namespace fs = std::filesystem;
extern char** environ;

namespace {
struct SamRead : ::testing::Test {
    // Per process: ctest runs the cases of this fixture in parallel.
    fs::path dir = fs::temp_directory_path() / ("sam_read_cli_test_" + std::to_string(::getpid()));
    std::string tool = std::string(sam::test::tools_dir) + "/sam-read/sam-read";
    void SetUp() override {
        fs::create_directories(dir);
        torch::manual_seed(1);
        sam::nodes::NodeModel m;
        m.net = sam::nodes::NodeNet(sam::nodes::NodeNetOptions{});
        m.params = sam::nodes::NodeModelParams::defaults_for("sketch");
        m.params.threshold = 0.0;  // every grid point survives: clustering decides the nodes
        m.save((dir / "m.pt").string());
        cv::Mat img(60, 90, CV_8UC3, cv::Scalar::all(255));
        cv::line(img, {5, 30}, {85, 30}, cv::Scalar::all(0), 3);
        sam::io::write_image(img, (dir / "map.png").string());
        std::ofstream(dir / "dest.txt") << "10 10\n";
    }
    void TearDown() override { fs::remove_all(dir); }
    int run(const std::string& args) {
        return WEXITSTATUS(std::system((tool + " " + args + " 2> " + (dir / "err.txt").string()).c_str()));
    }
};
}  // namespace

TEST_F(SamRead, FileInGraphmlOut) {
    const auto d = dir.string();
    ASSERT_EQ(run("--stage nodes --model " + d + "/m.pt --destinations " + d + "/dest.txt " + d + "/map.png -o " + d + "/out.graphml"), 0);
    sam::Sam s = sam::io::read_graphml(d + "/out.graphml");
    EXPECT_GT(s.count(sam::NodeKind::changepoint), 0u);
    EXPECT_EQ(s.count(sam::NodeKind::destination), 1u);
    EXPECT_EQ(s.props().provenance.tool, "sam-read");
    EXPECT_NE(s.props().provenance.parameters.find("\"stage\":\"nodes\""), std::string::npos);
    EXPECT_EQ(s.props().image_width, 90);
    for (auto v : s.nodes())
        if (s.node(v).kind == sam::NodeKind::changepoint) {
            EXPECT_TRUE(s.node(v).score.has_value());
        }
}

TEST_F(SamRead, ScoresHeatMapHasTheMapsSize) {
    const auto d = dir.string();
    ASSERT_EQ(run("--stage nodes --model " + d + "/m.pt " + d + "/map.png -o " + d + "/n.graphml --scores " + d + "/s.png"), 0);
    const cv::Mat heat = sam::io::read_image(d + "/s.png");
    const cv::Mat map = sam::io::read_image(d + "/map.png");
    EXPECT_EQ(heat.size(), map.size());
    EXPECT_GT(cv::norm(heat, map, cv::NORM_L1), 0.0);  // not the map itself
}

TEST_F(SamRead, StdinToStdoutIsDeterministic) {
    const auto d = dir.string();
    ASSERT_EQ(run("--model " + d + "/m.pt - < " + d + "/map.png > " + d + "/a.graphml"), 0);
    ASSERT_EQ(run("--model " + d + "/m.pt - < " + d + "/map.png > " + d + "/b.graphml"), 0);
    std::ifstream a(d + "/a.graphml"), b(d + "/b.graphml");
    std::string sa((std::istreambuf_iterator<char>(a)), {}), sb((std::istreambuf_iterator<char>(b)), {});
    EXPECT_FALSE(sa.empty());
    EXPECT_EQ(sa, sb);
}

TEST_F(SamRead, ErrorsAndUsage) {
    const auto d = dir.string();
    std::ofstream(d + "/bad.pt") << "not a model";
    EXPECT_EQ(run("--model " + d + "/bad.pt " + d + "/map.png"), 1);
    EXPECT_EQ(run("--model " + d + "/m.pt " + d + "/missing.png"), 1);
    // No map type, no model: refused, never read with the sketch models by default.
    EXPECT_EQ(run("--stage nodes " + d + "/map.png -o " + d + "/default.graphml"), 2);
    {
        std::ifstream e(dir / "err.txt");
        const std::string msg((std::istreambuf_iterator<char>(e)), {});
        EXPECT_NE(msg.find("give --type"), std::string::npos) << msg;
    }
    EXPECT_FALSE(fs::exists(dir / "default.graphml"));
    EXPECT_EQ(run("--model " + d + "/m.pt --edge-model " + d + "/missing.pt " + d + "/map.png"), 1);
    EXPECT_EQ(run("--stage nodes --model " + d + "/m.pt --scores " + d + "/s.jpg " + d + "/map.png -o " + d + "/x.graphml"), 2);
    EXPECT_FALSE(fs::exists(dir / "x.graphml"));
    EXPECT_EQ(run("--stage nodes --model " + d + "/m.pt --scores - " + d + "/map.png"), 2);  // two outputs on stdout
    EXPECT_EQ(run("--stage bogus --model " + d + "/m.pt " + d + "/map.png"), 2);
    EXPECT_EQ(run("--stage nodes --nodes-from " + d + "/out.graphml --model " + d + "/m.pt " + d + "/map.png"), 2);
    EXPECT_EQ(run("--bogus"), 2);
    EXPECT_EQ(run("--help > /dev/null"), 0);
    // Option values out of their range are usage errors, not silently replaced or used as
    // given (NaN passes CLI::Range, so every real-valued option uses cli::finite_range).
    for (const char* bad : {"--grid-step -1", "--grid-step 0", "--threshold nan", "--threshold 1.5", "--threshold inf",
                            "--cluster-radius -5", "--cluster-radius nan", "--refine -1", "--refine 3", "--threads 0",
                            "--min-cluster-size 0", "--edge-threshold nan", "--edge-batch 0", "--max-detour -1",
                            "--max-detour nan", "--ink-threshold 300", "--scale nan", "--scale -1", "--views 3"}) {
        EXPECT_EQ(run(std::string(bad) + " --model " + d + "/m.pt " + d + "/map.png -o " + d + "/bad.graphml"), 2) << bad;
        EXPECT_FALSE(fs::exists(dir / "bad.graphml")) << bad;
    }
    // --nodes-from a graph with a NaN position: refused with the file named (it used to be
    // written out as NaN).
    {
        sam::Sam nan_sam;
        nan_sam.props().image_width = 90;
        nan_sam.props().image_height = 60;
        nan_sam.add_node(sam::NodeKind::changepoint, std::nan(""), 3, "n0");
        sam::io::write_graphml(nan_sam, d + "/nan.graphml");
        EXPECT_EQ(run("--type sketch --nodes-from " + d + "/nan.graphml " + d + "/map.png -o " + d + "/nan_out.graphml"), 1);
        std::ifstream e(dir / "err.txt");
        const std::string msg((std::istreambuf_iterator<char>(e)), {});
        EXPECT_NE(msg.find("nan.graphml: node 'n0' has no finite position"), std::string::npos) << msg;
        EXPECT_FALSE(fs::exists(dir / "nan_out.graphml"));
    }
    EXPECT_EQ(run("--stage nodes --threshold 0.5 --grid-step 2 --cluster-radius 8 --refine 4 --threads 1 --model " + d + "/m.pt " + d +
                  "/map.png -o " + d + "/good.graphml"),
              0)
        << "in-range values still work";
}

// --scale reads a resampled map and hands the SAM back in the input's own pixels: a map drawn
// at twice the size, read at --scale 0.5, gives the original map's nodes, doubled.
TEST_F(SamRead, ScaleReadsAResampledMapInItsOwnPixels) {
    const auto d = dir.string();
    const cv::Mat map = sam::io::read_image(d + "/map.png");
    cv::Mat big;
    cv::resize(map, big, {}, 2.0, 2.0, cv::INTER_NEAREST);  // INTER_AREA at 0.5 gives the map back exactly
    sam::io::write_image(big, d + "/big.png");
    std::ofstream(d + "/dest2.txt") << "20.5 20.5\n";  // the original's (10, 10) in the big map's pixels (centres)
    ASSERT_EQ(run("--stage nodes --model " + d + "/m.pt --destinations " + d + "/dest.txt " + d + "/map.png -o " + d + "/a.graphml"), 0);
    ASSERT_EQ(run("--stage nodes --model " + d + "/m.pt --scale 0.5 --destinations " + d + "/dest2.txt " + d + "/big.png -o " + d +
                  "/b.graphml"),
              0);
    const sam::Sam a = sam::io::read_graphml(d + "/a.graphml");
    const sam::Sam b = sam::io::read_graphml(d + "/b.graphml");
    EXPECT_EQ(b.props().image_width, 180);
    EXPECT_EQ(b.props().image_height, 120);
    EXPECT_NE(b.props().provenance.parameters.find("\"scale\":0.5"), std::string::npos);
    ASSERT_EQ(a.num_nodes(), b.num_nodes());
    ASSERT_GT(a.count(sam::NodeKind::changepoint), 0u);
    auto ia = a.nodes().begin();
    for (auto v : b.nodes()) {
        const auto& na = a.node(*ia++);
        EXPECT_EQ(b.node(v).kind, na.kind);
        EXPECT_NEAR(b.node(v).x, (na.x + 0.5) * 2 - 0.5, 1e-6);
        EXPECT_NEAR(b.node(v).y, (na.y + 0.5) * 2 - 0.5, 1e-6);
    }
    EXPECT_EQ(run("--model " + d + "/m.pt --scale 0 " + d + "/map.png"), 2);
    EXPECT_EQ(run("--model " + d + "/m.pt --scale 17 " + d + "/map.png"), 2);
    EXPECT_EQ(run("--stage nodes --model " + d + "/m.pt --scale 2 --scores " + d + "/s.png " + d + "/map.png"), 2);
    EXPECT_EQ(run("--model " + d + "/m.pt --scale 0.1 " + d + "/map.png -o " + d + "/tiny.graphml"), 1);  // 9 x 6 px
    EXPECT_FALSE(fs::exists(dir / "tiny.graphml"));
}

// --px-per-metre P resamples by the model's native scale / P (its card's native_scale): a map
// drawn at 40 px/m read by a model native at 20 px/m is the --scale 0.5 read, node for node.
// Without a native scale in the card, with --scale, or with --scores it is a usage error.
TEST_F(SamRead, PxPerMetreResamplesToTheModelsNativeScale) {
    const auto d = dir.string();
    {
        sam::nodes::NodeModel m = sam::nodes::NodeModel::load(d + "/m.pt");
        m.card["native_scale"] = {{"px_per_metre", 20}, {"range", {15, 30}}, {"maps", 2}};
        m.save(d + "/native.pt");
    }
    const cv::Mat map = sam::io::read_image(d + "/map.png");
    cv::Mat big;
    cv::resize(map, big, {}, 2.0, 2.0, cv::INTER_NEAREST);
    sam::io::write_image(big, d + "/big.png");
    std::ofstream(d + "/dest2.txt") << "20.5 20.5\n";
    const std::string common = "--stage nodes --model " + d + "/native.pt --destinations " + d + "/dest2.txt " + d + "/big.png";
    ASSERT_EQ(run(common + " --scale 0.5 -o " + d + "/by_scale.graphml"), 0);
    ASSERT_EQ(run(common + " --px-per-metre 40 -v -o " + d + "/by_ppm.graphml"), 0);
    {
        std::ifstream e(dir / "err.txt");
        const std::string log((std::istreambuf_iterator<char>(e)), {});
        EXPECT_NE(log.find("map at 40 px/m, "), std::string::npos) << log;
        EXPECT_NE(log.find("native.pt's native scale 20 px/m: resampled by 0.5\n"), std::string::npos) << log;
    }
    const sam::Sam a = sam::io::read_graphml(d + "/by_scale.graphml");
    const sam::Sam b = sam::io::read_graphml(d + "/by_ppm.graphml");
    ASSERT_GT(a.count(sam::NodeKind::changepoint), 0u);
    ASSERT_EQ(a.num_nodes(), b.num_nodes());
    auto ia = a.nodes().begin();
    for (auto v : b.nodes()) {
        const auto& na = a.node(*ia++);
        EXPECT_DOUBLE_EQ(b.node(v).x, na.x);
        EXPECT_DOUBLE_EQ(b.node(v).y, na.y);
    }
    EXPECT_EQ(b.props().image_width, 180);
    const auto params = nlohmann::json::parse(b.props().provenance.parameters);
    EXPECT_EQ(params["scale"], 0.5);
    EXPECT_EQ(params["px_per_metre"], 40);
    EXPECT_EQ(params["native_px_per_metre"], 20);
    // At the native scale nothing is resampled: the plain read.
    ASSERT_EQ(run("--stage nodes --model " + d + "/native.pt --px-per-metre 20 " + d + "/map.png -o " + d + "/same.graphml"), 0);
    ASSERT_EQ(run("--stage nodes --model " + d + "/native.pt " + d + "/map.png -o " + d + "/plain.graphml"), 0);
    EXPECT_EQ(sam::io::read_graphml(d + "/same.graphml").num_nodes(), sam::io::read_graphml(d + "/plain.graphml").num_nodes());
    // Usage errors, nothing written.
    for (const std::string& bad : {"--model " + d + "/m.pt --px-per-metre 40",  // no native scale in the card
                                  "--model " + d + "/native.pt --px-per-metre 40 --scale 0.5",
                                  "--model " + d + "/native.pt --px-per-metre 0", "--model " + d + "/native.pt --px-per-metre -4",
                                  "--model " + d + "/native.pt --px-per-metre nan", "--model " + d + "/native.pt --px-per-metre x",
                                  "--model " + d + "/native.pt --px-per-metre 1",  // 20 times larger: over 16
                                  "--model " + d + "/native.pt --px-per-metre 40 --scores " + d + "/s.png"}) {
        EXPECT_EQ(run("--stage nodes " + bad + " " + d + "/big.png -o " + d + "/bad.graphml"), 2) << bad;
        EXPECT_FALSE(fs::exists(dir / "bad.graphml")) << bad;
    }
    std::ifstream e(dir / "err.txt");
    const std::string last((std::istreambuf_iterator<char>(e)), {});
    EXPECT_NE(last.find("--scores"), std::string::npos) << last;
    run("--stage nodes --model " + d + "/m.pt --px-per-metre 40 " + d + "/big.png -o " + d + "/bad.graphml");
    std::ifstream e2(dir / "err.txt");
    const std::string none((std::istreambuf_iterator<char>(e2)), {});
    EXPECT_NE(none.find("m.pt records no native scale"), std::string::npos) << none;
}

namespace {
std::vector<std::string> names_in(const fs::path& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
}
std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), {});
}
}  // namespace

// A read that fails late (here: the edge model, loaded after the nodes stage and the score
// grid) leaves none of its outputs: they are written only when the whole read has succeeded.
TEST_F(SamRead, AFailedReadLeavesNoOutputs) {
    const auto d = dir.string();
    const fs::path out = dir / "out";
    fs::create_directories(out);
    const std::string o = out.string();
    EXPECT_EQ(run("--model " + d + "/m.pt --edge-model " + d + "/missing.pt " + d + "/map.png -o " + o + "/sam.graphml --scores " + o +
                  "/s.png --draw " + o + "/d.png"),
              1);
    EXPECT_NE(slurp(dir / "err.txt").find("missing.pt"), std::string::npos) << slurp(dir / "err.txt");
    EXPECT_TRUE(names_in(out).empty()) << names_in(out).size() << " files left, the first " << names_in(out).front();
}

// An output that may not be written fails before any work: the existing file is reported, not
// the (later) missing model; so is a folder that does not exist, and two outputs named alike.
TEST_F(SamRead, OutputsAreCheckedBeforeTheRead) {
    const auto d = dir.string();
    std::ofstream(dir / "taken.graphml") << "mine";
    EXPECT_EQ(run("--model " + d + "/no-such-model.pt " + d + "/map.png -o " + d + "/taken.graphml"), 1);
    EXPECT_NE(slurp(dir / "err.txt").find("taken.graphml: exists"), std::string::npos) << slurp(dir / "err.txt");
    EXPECT_EQ(slurp(dir / "taken.graphml"), "mine");
    EXPECT_EQ(run("--model " + d + "/no-such-model.pt " + d + "/map.png -o " + d + "/x.graphml --draw " + d + "/no/such/folder/d.png"), 1);
    EXPECT_NE(slurp(dir / "err.txt").find("does not exist"), std::string::npos) << slurp(dir / "err.txt");
    EXPECT_FALSE(fs::exists(dir / "x.graphml"));
    EXPECT_EQ(run("--model " + d + "/m.pt " + d + "/map.png -o " + d + "/same.png --draw " + d + "/same.png"), 2);
}

// --type is required unless a file the user gave says the map type (the --model card, the
// --nodes-from graph); what was taken from there is said at the default log level.
TEST_F(SamRead, TypeIsGivenOrTakenFromTheModelCard) {
    const auto d = dir.string();
    ASSERT_EQ(run("--stage nodes --model " + d + "/m.pt " + d + "/map.png -o " + d + "/a.graphml"), 0) << slurp(dir / "err.txt");
    EXPECT_NE(slurp(dir / "err.txt").find("sam-read: map type sketch, from the card of " + d + "/m.pt"), std::string::npos)
        << slurp(dir / "err.txt");
    ASSERT_EQ(run("--stage nodes --model " + d + "/m.pt " + d + "/map.png -q -o " + d + "/b.graphml"), 0);
    EXPECT_EQ(slurp(dir / "err.txt"), "");
    ASSERT_EQ(run("--stage nodes --type sketch --model " + d + "/m.pt " + d + "/map.png -o " + d + "/c.graphml"), 0);
    EXPECT_EQ(slurp(dir / "err.txt").find("map type"), std::string::npos) << slurp(dir / "err.txt");
    EXPECT_EQ(slurp(dir / "a.graphml"), slurp(dir / "c.graphml"));
    // A batch: every map needs a type (--type, the manifest's column, or the --model card),
    // and the card's is said once, not once a map.
    fs::create_directories(dir / "out");
    EXPECT_EQ(run("--stage nodes --out-dir " + d + "/out " + d + "/map.png"), 2);
    EXPECT_NE(slurp(dir / "err.txt").find("map.png: no map type"), std::string::npos) << slurp(dir / "err.txt");
    fs::copy_file(dir / "map.png", dir / "map2.png");
    ASSERT_EQ(run("--stage nodes --model " + d + "/m.pt --out-dir " + d + "/out " + d + "/map.png " + d + "/map2.png"), 0);
    const std::string err = slurp(dir / "err.txt");
    EXPECT_NE(err.find("map type sketch, from the card"), std::string::npos) << err;
    EXPECT_EQ(err.find("map type"), err.rfind("map type")) << err;
}

// A missing output folder, an existing --report or an --out-dir that is not a folder fail at
// once (exit 1), before a model is looked at: at -v the node model is logged before it loads,
// and that line never comes.
TEST_F(SamRead, UnwritableOutputsFailBeforeTheModelsLoad) {
    const auto d = dir.string();
    ASSERT_EQ(run("-v --stage nodes --model " + d + "/m.pt " + d + "/map.png -o " + d + "/ok.graphml"), 0);
    EXPECT_NE(slurp(dir / "err.txt").find("node model " + d + "/m.pt"), std::string::npos) << slurp(dir / "err.txt");
    for (const std::string& args : {"--type sketch " + d + "/map.png -o " + d + "/no/such/folder/out.graphml",
                                    "--type sketch " + d + "/map.png --draw " + d + "/no/such/folder/d.png",
                                    "--type sketch --out-dir " + d + "/no/such/folder " + d + "/map.png"}) {
        EXPECT_EQ(run("-v " + args), 1) << args;
        const std::string err = slurp(dir / "err.txt");
        EXPECT_NE(err.find("no/such/folder"), std::string::npos) << args << ": " << err;
        EXPECT_EQ(err.find("node model"), std::string::npos) << args << ": " << err;
    }
    std::ofstream(dir / "taken.jsonl") << "mine";
    fs::create_directories(dir / "out");
    EXPECT_EQ(run("-v --type sketch --out-dir " + d + "/out --report " + d + "/taken.jsonl " + d + "/map.png"), 1);
    const std::string err = slurp(dir / "err.txt");
    EXPECT_NE(err.find("taken.jsonl: exists (use --overwrite to replace it)"), std::string::npos) << err;
    EXPECT_EQ(err.find("node model"), std::string::npos) << err;
    EXPECT_EQ(slurp(dir / "taken.jsonl"), "mine");
}

// --threads defaults to the machine's cores, and the help says so without a number.
TEST_F(SamRead, ThreadsDefaultToTheCores) {
    const std::string help = (dir / "help.txt").string();
    ASSERT_EQ(run("--help > " + help), 0);
    const std::string text = slurp(help);
    const auto at = text.find("--threads");
    ASSERT_NE(at, std::string::npos) << text;
    EXPECT_NE(text.find("(default: number of cores)", at), std::string::npos) << text;
}

// SIGINT or SIGTERM during a read removes the outputs' temporary files; the process ends by the
// signal, as a shell expects.
TEST_F(SamRead, InterruptLeavesNoFiles) {
    cv::Mat big(1400, 2000, CV_8UC3, cv::Scalar::all(255));
    for (int x = 100; x < 2000; x += 300) cv::line(big, {x, 50}, {x, 1350}, cv::Scalar::all(0), 3);
    sam::io::write_image(big, (dir / "big.png").string());
    for (int sig : {SIGINT, SIGTERM}) {
        const fs::path out = dir / ("out" + std::to_string(sig));
        fs::create_directories(out);
        const std::string m = (dir / "m.pt").string(), map = (dir / "big.png").string(), o = (out / "sam.graphml").string(),
                          pic = (out / "sam.png").string();
        // Per-patch scoring of a 2000 x 1400 map takes minutes: the signal always comes mid-read.
        std::vector<std::string> args = {tool, "--stage", "nodes", "--per-patch", "--threads", "1", "--model", m, map, "-o", o, "--draw", pic};
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        pid_t pid = 0;
        ASSERT_EQ(::posix_spawn(&pid, tool.c_str(), nullptr, nullptr, argv.data(), environ), 0);
        // The temporary files appear as soon as the options are checked, before the model loads.
        bool seen = false;
        for (int i = 0; i < 20000 && !seen; ++i) {
            for (const auto& n : names_in(out)) seen = seen || n.find(".tmp-") != std::string::npos;
            if (!seen) ::usleep(1000);
        }
        int status = 0;
        ::kill(pid, seen ? sig : SIGKILL);
        ASSERT_EQ(::waitpid(pid, &status, 0), pid);
        ASSERT_TRUE(seen) << "the read ended before its temporary files were seen";
        ASSERT_TRUE(WIFSIGNALED(status)) << "exit " << WEXITSTATUS(status) << ": the read ended before the signal";
        EXPECT_EQ(WTERMSIG(status), sig);
        EXPECT_TRUE(names_in(out).empty()) << "signal " << sig << " left " << names_in(out).front();
    }
}

// --- batch mode (issue 12) -------------------------------------------------------------------

// Several maps in one process: each SAM has the bytes of reading its map alone (but for the
// thread count in the provenance, the same here), a bad map is reported by name, leaves no
// output and does not stop the others, and the report has a line per map.
TEST_F(SamRead, BatchMatchesSingleReadsAndIsolatesFailures) {
    const auto d = dir.string();
    cv::Mat img(70, 100, CV_8UC3, cv::Scalar::all(255));
    cv::line(img, {50, 5}, {50, 65}, cv::Scalar::all(0), 3);
    sam::io::write_image(img, d + "/other.png");
    std::ofstream(dir / "bad.png") << "not a picture";
    fs::create_directories(dir / "out");
    const std::string common = "--stage nodes --threads 1 --model " + d + "/m.pt ";
    EXPECT_EQ(run(common + "--out-dir " + d + "/out " + d + "/map.png " + d + "/bad.png " + d + "/other.png --report " + d +
                  "/report.jsonl --draw svg"),
              1);
    const std::string err = slurp(dir / "err.txt");
    EXPECT_NE(err.find("bad.png: not an image"), std::string::npos) << err;
    EXPECT_NE(err.find("2 of 3 maps read, 1 failed"), std::string::npos) << err;
    EXPECT_EQ(names_in(dir / "out"), (std::vector<std::string>{"map.graphml", "map.sam.svg", "other.graphml", "other.sam.svg"}));
    for (const char* m : {"map", "other"}) {
        ASSERT_EQ(run(common + d + "/" + m + ".png -o " + d + "/" + m + ".single.graphml"), 0);
        EXPECT_EQ(slurp(dir / "out" / (std::string(m) + ".graphml")), slurp(dir / (std::string(m) + ".single.graphml"))) << m;
    }
    std::ifstream report(dir / "report.jsonl");
    std::vector<nlohmann::json> lines;
    for (std::string line; std::getline(report, line);) lines.push_back(nlohmann::json::parse(line));
    ASSERT_EQ(lines.size(), 3u);
    EXPECT_EQ(lines[0]["status"], "ok");
    EXPECT_GT(lines[0]["nodes"].get<int>(), 0);
    EXPECT_EQ(lines[1]["status"], "failed");
    EXPECT_NE(lines[1]["error"].get<std::string>().find("bad.png"), std::string::npos);
    EXPECT_FALSE(lines[1].contains("nodes"));
    EXPECT_EQ(lines[2]["input"], d + "/other.png");
    EXPECT_EQ(lines[2]["output"], d + "/out/other.graphml");

    // Resumed: the finished maps are left alone, the bad one fails again.
    const auto before = slurp(dir / "out" / "map.graphml");
    EXPECT_EQ(run(common + "--out-dir " + d + "/out " + d + "/map.png " + d + "/bad.png " + d + "/other.png --skip-existing --report " +
                  d + "/again.csv"),
              1);
    const std::string csv = slurp(dir / "again.csv");
    EXPECT_EQ(csv.substr(0, csv.find('\n')), "input,output,status,nodes,edges,seconds,error");
    EXPECT_NE(csv.find(d + "/map.png," + d + "/out/map.graphml,skipped"), std::string::npos) << csv;
    EXPECT_NE(csv.find(",failed,"), std::string::npos) << csv;
    EXPECT_EQ(slurp(dir / "out" / "map.graphml"), before);
    EXPECT_EQ(run(common + "--out-dir " + d + "/out " + d + "/map.png " + d + "/other.png --skip-existing"), 0);
    // Without --skip-existing or --overwrite an existing output is that map's failure.
    EXPECT_EQ(run(common + "--out-dir " + d + "/out " + d + "/map.png"), 1);
    EXPECT_NE(slurp(dir / "err.txt").find("map.graphml: exists"), std::string::npos);
}

// --manifest: per-map destinations, outputs and types, paths relative to the manifest; a header
// may name the columns in any order.
TEST_F(SamRead, BatchManifestColumns) {
    const auto d = dir.string();
    fs::create_directories(dir / "list" / "res");
    fs::copy_file(dir / "map.png", dir / "list" / "a.png");
    fs::copy_file(dir / "dest.txt", dir / "list" / "a.txt");
    std::ofstream(dir / "list" / "maps.csv") << "# two reads of one map\noutput,image,destinations\nres/one.graphml,a.png,a.txt\n"
                                                "res/two.graphml,a.png,\n";
    ASSERT_EQ(run("--stage nodes --model " + d + "/m.pt --manifest " + d + "/list/maps.csv"), 0) << slurp(dir / "err.txt");
    const sam::Sam one = sam::io::read_graphml(d + "/list/res/one.graphml");
    const sam::Sam two = sam::io::read_graphml(d + "/list/res/two.graphml");
    EXPECT_EQ(one.count(sam::NodeKind::destination), 1u);
    EXPECT_EQ(two.count(sam::NodeKind::destination), 0u);
    EXPECT_EQ(one.count(sam::NodeKind::changepoint), two.count(sam::NodeKind::changepoint));
    // Without a header: image[,destinations][,output][,type]; a bad type names the line.
    std::ofstream(dir / "list" / "bad.csv") << "a.png,,res/three.graphml,sketch\na.png,,res/four.graphml,road\n";
    EXPECT_EQ(run("--stage nodes --model " + d + "/m.pt --manifest " + d + "/list/bad.csv"), 1);
    EXPECT_NE(slurp(dir / "err.txt").find("bad.csv:2: type 'road'"), std::string::npos) << slurp(dir / "err.txt");
    EXPECT_FALSE(fs::exists(dir / "list" / "res" / "three.graphml"));  // refused before any read
}

TEST_F(SamRead, BatchUsageErrors) {
    const auto d = dir.string();
    const std::string m = "--stage nodes --model " + d + "/m.pt ";
    fs::create_directories(dir / "out");
    EXPECT_EQ(run(m + d + "/map.png " + d + "/map.png"), 2);  // two maps, no --out-dir
    EXPECT_NE(slurp(dir / "err.txt").find("--out-dir"), std::string::npos);
    EXPECT_EQ(run(m + "--out-dir " + d + "/out " + d + "/map.png " + d + "/out/../map.png"), 2);
    EXPECT_NE(slurp(dir / "err.txt").find("written by two maps"), std::string::npos) << slurp(dir / "err.txt");
    EXPECT_EQ(run(m + "--out-dir " + d + "/out " + d + "/map.png -o " + d + "/x.graphml"), 2);
    EXPECT_EQ(run(m + "--out-dir " + d + "/out " + d + "/map.png --scores " + d + "/s.png"), 2);
    EXPECT_EQ(run(m + "--out-dir " + d + "/out " + d + "/map.png --draw " + d + "/d.png"), 2);
    EXPECT_EQ(run(m + "--out-dir " + d + "/out - < " + d + "/map.png"), 2);
    EXPECT_EQ(run(m + "--out-dir " + d + "/nowhere " + d + "/map.png"), 1);
    EXPECT_TRUE(names_in(dir / "out").empty());
}

// An interrupted batch: the maps read so far stay, the current one leaves no files, the report
// ends at the last finished map, and --skip-existing takes it from there.
TEST_F(SamRead, BatchInterruptKeepsFinishedMapsAndTheReport) {
    cv::Mat big(1400, 2000, CV_8UC3, cv::Scalar::all(255));
    for (int x = 100; x < 2000; x += 300) cv::line(big, {x, 50}, {x, 1350}, cv::Scalar::all(0), 3);
    sam::io::write_image(big, (dir / "big.png").string());
    const fs::path out = dir / "out";
    fs::create_directories(out);
    const std::string report = (dir / "report.jsonl").string();
    // Per-patch scoring of the big map takes minutes: the signal always comes while it is read.
    std::vector<std::string> args = {tool, "--stage", "nodes", "--per-patch", "--threads", "1", "--model", (dir / "m.pt").string(),
                                     "--out-dir", out.string(), "--report", report, (dir / "map.png").string(),
                                     (dir / "big.png").string()};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    ASSERT_EQ(::posix_spawn(&pid, tool.c_str(), nullptr, nullptr, argv.data(), environ), 0);
    bool seen = false;  // the big map's temporary file
    for (int i = 0; i < 60000 && !seen; ++i) {
        for (const auto& n : names_in(out)) seen = seen || n.find("big.graphml.tmp-") != std::string::npos;
        if (!seen) ::usleep(1000);
    }
    ::kill(pid, seen ? SIGINT : SIGKILL);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(seen) << "the big map's temporary file never appeared";
    ASSERT_TRUE(WIFSIGNALED(status));
    EXPECT_EQ(WTERMSIG(status), SIGINT);
    EXPECT_EQ(names_in(out), std::vector<std::string>{"map.graphml"});
    const std::string lines = slurp(report);
    EXPECT_EQ(std::count(lines.begin(), lines.end(), '\n'), 1) << lines;
    EXPECT_NE(lines.find("\"status\":\"ok\""), std::string::npos) << lines;
}
