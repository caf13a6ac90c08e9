// The trainers are deterministic (issue 16): the same seed and data give the same weights,
// bit for bit, on a second run and with another --threads (LibTorch runs every operation on
// one thread, see nn::set_threads), and the same model file apart from what the card says about
// the run itself (seconds, the thread count). Tiny runs: a few steps on two small generated maps.
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "../cli/determinism.hpp"
#include "../cli/tool_runner.hpp"
#include "../io/test_util.hpp"
#include "sam/io/file.hpp"
#include "sam/nav/gln.hpp"
#include "sam/nn/model_file.hpp"

namespace sam {
namespace {

namespace fs = std::filesystem;
using test::run_tool;

// The card without what describes the run rather than the model: wall-clock seconds and the
// thread count (both recorded on purpose).
nlohmann::json run_free(nlohmann::json j) {
    if (j.is_object()) {
        j.erase("seconds");
        j.erase("threads");
        for (auto& [k, v] : j.items()) v = run_free(v);
    } else if (j.is_array()) {
        for (auto& v : j) v = run_free(v);
    }
    return j;
}

class TrainDeterminism : public ::testing::Test {
protected:
    // One folder per process: ctest runs each case in a process of its own, side by side, and one
    // case's TearDownTestSuite must not remove the folder another is training into.
    static fs::path dir() {
        return fs::path(test::binary_dir) / "scratch" / ("determinism_train_" + std::to_string(::getpid()));
    }
    static void SetUpTestSuite() {
        fs::remove_all(dir());
        const auto r = run_tool("sam-synth", "--type sketch --seed 7 --count 2 --out " + (dir() / "maps").string(), {},
                                "det_train");
        ASSERT_EQ(r.rc, 0) << r.err;
    }
    static void TearDownTestSuite() { fs::remove_all(dir()); }

    static void train(const std::string& command, const std::string& out) {
        const auto r = run_tool("sam-train-export", "-q " + command + " -o " + (dir() / out).string(), {}, "det_train");
        ASSERT_EQ(r.rc, 0) << r.err;
    }

    // Three runs: --threads 1, again, and --threads 2 (with other OpenMP settings).
    static void expect_same_model(const std::string& name, const std::string& command) {
        train(command + " --threads 1", name + "_a.pt");
        train(command + " --threads 1", name + "_b.pt");
        {
            test::ScopedEnv omp("OMP_NUM_THREADS", "1");
            train(command + " --threads 2", name + "_c.pt");
        }
        const auto a = nn::read_model_file((dir() / (name + "_a.pt")).string());
        ASSERT_FALSE(a.weights.empty());
        for (const char* other : {"_b.pt", "_c.pt"}) {
            const auto b = nn::read_model_file((dir() / (name + other)).string());
            EXPECT_TRUE(a.weights == b.weights) << name << other << ": the weights differ";
            EXPECT_EQ(run_free(a.card), run_free(b.card)) << name << other;
        }
    }
};

// phi_node: SupCon pre-training, fine-tuning, and tuning beta_cp on a held-out map (the dense
// scoring of validation runs side by side on --threads threads).
TEST_F(TrainDeterminism, NodeModelSameSeedSameWeights) {
    expect_same_model(
        "node", "node --type sketch --data " + (dir() / "maps").string() +
                    " --val-maps sketch_000008 --pretrain-steps 3 --finetune-steps 3 --batch 8 --width 0.35 --seed 3");
}

// phi_edge: one window, SupCon then the assignment loss, (B)/(C) on a held-out map.
TEST_F(TrainDeterminism, EdgeModelSameSeedSameWeights) {
    expect_same_model(
        "edge",
        "edge --type sketch --data " + (dir() / "maps").string() +
            " --val-maps sketch_000008 --windows 200 --supcon-steps 3 --steps 3 --batch 4 --width 0.35 --seed 3");
    // The edge card names its data too (issue 13).
    const auto card = nn::read_model_file((dir() / "edge_a.pt").string()).card;
    EXPECT_EQ(card["training_data"]["sources"], nlohmann::json::array({(dir() / "maps").string()}));
    EXPECT_EQ(card["training_data"]["maps"], nlohmann::json::array({"sketch_000007"}));
    EXPECT_EQ(card["training_data"]["validation"], nlohmann::json::array({"sketch_000008"}));
    EXPECT_EQ(card["licence"], "unspecified");
    EXPECT_NE(card["intended_use"].get<std::string>().find("edge stage"), std::string::npos);
}

// The GLN (sam-nav's localiser): its card holds no wall-clock time, so the same run gives the
// same file; another --threads changes only the recorded thread count.
TEST_F(TrainDeterminism, GlnSameSeedSameBytes) {
    const std::string command =
        "gln --variant sls --seed 0 --worlds 1 --val-seed 100000 --val-worlds 1 --routes 1 --epochs 2 "
        "--feature 8 --hidden 8 --blocks 1 --train-seed 3";
    train(command + " --threads 1", "gln_a.gln");
    train(command + " --threads 1", "gln_b.gln");
    {
        test::ScopedEnv omp("OMP_NUM_THREADS", "1");
        train(command + " --threads 2", "gln_c.gln");
    }
    const std::string a = test::slurp(dir() / "gln_a.gln");
    EXPECT_EQ(a, test::slurp(dir() / "gln_b.gln"));
    const auto ca = nav::Gln::parse(a, "gln_a.gln").card();
    const auto cc = nav::Gln::parse(test::slurp(dir() / "gln_c.gln"), "gln_c.gln").card();
    EXPECT_EQ(ca.at("weights_fnv1a64"), cc.at("weights_fnv1a64"));
    EXPECT_EQ(run_free(ca), run_free(cc));
}

// The cards say what a model is for and where it came from (issue 13): --licence, --intended-use,
// --limitations, --date, else SOURCE_DATE_EPOCH's day, else no date (never the clock: the same
// run gives the same card); the training maps and their sources; a bad date fails before training.
TEST_F(TrainDeterminism, CardsRecordProvenance) {
    const std::string gln =
        "gln --variant sls --seed 0 --worlds 1 --val-worlds 0 --routes 1 --epochs 1 --feature 8 --hidden 8 --blocks 1";
    {
        test::ScopedEnv epoch("SOURCE_DATE_EPOCH", std::nullopt);
        train(gln + " --licence CC0-1.0 --intended-use 'a test' --limitations 'tiny' --date 2026-12-19", "p1.gln");
        train(gln, "p2.gln");
        const auto r = run_tool("sam-train-export", gln + " --date 2026-02-30 -o " + (dir() / "p3.gln").string(), {}, "det_train");
        EXPECT_EQ(r.rc, 2) << r.err;
        EXPECT_NE(r.err.find("--date"), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(dir() / "p3.gln"));
    }
    {
        test::ScopedEnv epoch("SOURCE_DATE_EPOCH", std::string("1766102400"));
        train(gln, "p4.gln");
    }
    auto card = [&](const char* f) { return nav::Gln::parse(test::slurp(dir() / f), f).card(); };
    const auto c1 = card("p1.gln"), c2 = card("p2.gln"), c4 = card("p4.gln");
    EXPECT_EQ(c1["licence"], "CC0-1.0");
    EXPECT_EQ(c1["intended_use"], "a test");
    EXPECT_EQ(c1["limitations"], "tiny");
    EXPECT_EQ(c1["date"], "2026-12-19");
    EXPECT_EQ(c2["licence"], "unspecified");
    EXPECT_NE(c2["intended_use"].get<std::string>().find("sam-nav"), std::string::npos);
    EXPECT_FALSE(c2["limitations"].get<std::string>().empty());
    EXPECT_TRUE(c2["date"].is_null());
    EXPECT_EQ(c4["date"], "2025-12-19");
    EXPECT_NE(c2["training_data"]["description"].get<std::string>().find("seeds 0-0"), std::string::npos)
        << c2["training_data"].dump();
    EXPECT_EQ(c2["training_data"]["worlds"], c1["training_data"]["worlds"]);

    // A node model names its maps and where they came from.
    test::ScopedEnv epoch("SOURCE_DATE_EPOCH", std::nullopt);
    const std::string maps = (dir() / "maps").string();
    train("node --type sketch --data " + maps +
              " --val-maps sketch_000008 --pretrain-steps 1 --finetune-steps 1 --batch 4 --width 0.35 --threads 1",
          "p5.pt");
    const auto n = nn::read_model_file((dir() / "p5.pt").string()).card;
    EXPECT_EQ(n["training_data"]["sources"], nlohmann::json::array({maps}));
    EXPECT_EQ(n["training_data"]["maps"], nlohmann::json::array({"sketch_000007"}));
    EXPECT_EQ(n["training_data"]["validation"], nlohmann::json::array({"sketch_000008"}));
    EXPECT_EQ(n["licence"], "unspecified");
    EXPECT_NE(n["intended_use"].get<std::string>().find("sketch"), std::string::npos);
    EXPECT_TRUE(n["date"].is_null());
}

}  // namespace
}  // namespace sam
