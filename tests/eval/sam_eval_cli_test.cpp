// CLI tests of sam-eval: exit codes 0/1/2/3, stdout content, manifests, bad input.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../cli/tool_runner.hpp"
#include "../io/test_util.hpp"
#include "sam/io/graphml.hpp"
#include "sam_fixture.hpp"

namespace sam {
namespace {

using test::run_tool;

class SamEvalCli : public ::testing::Test {
protected:
    void SetUp() override {
        dir = test::scratch_dir(std::string("sam_eval_cli_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        gt = (dir / "gt.graphml").string();
        io::write_graphml(test::lattice_sam(), gt);
        Sam moved = test::lattice_sam();
        moved.node(5).x += 21;  // beyond the 20 px radius; degree 8
        pred_moved = (dir / "moved.graphml").string();
        io::write_graphml(moved, pred_moved);
    }
    std::filesystem::path dir;
    std::string gt, pred_moved;
};

TEST_F(SamEvalCli, HelpAndUsageErrors) {
    auto r = run_tool("sam-eval", "--help");
    EXPECT_EQ(r.rc, 0);
    EXPECT_NE(r.out.find("--min-precision"), std::string::npos);
    EXPECT_EQ(run_tool("sam-eval", "").rc, 2);
    r = run_tool("sam-eval", gt);  // odd number of paths
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("pairs"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
    EXPECT_EQ(run_tool("sam-eval", gt + " " + gt + " --edges sideways").rc, 2);
    EXPECT_EQ(run_tool("sam-eval", gt + " " + gt + " --radius -3").rc, 2);
    r = run_tool("sam-eval", gt + " " + gt + " --min-precision A=2");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("--min-precision"), std::string::npos) << r.err;
    EXPECT_EQ(run_tool("sam-eval", gt + " " + gt + " --min-recall Q=0.5").rc, 2);
    EXPECT_EQ(run_tool("sam-eval", "- -").rc, 2);
}

TEST_F(SamEvalCli, IdenticalGivesOnes) {
    const auto r = run_tool("sam-eval", gt + " " + gt);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    EXPECT_NE(r.out.find("TOTAL (1 map)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("    12    12    12  1.000  1.000  1.000"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("    38    38    38  1.000  1.000  1.000"), std::string::npos) << r.out;
}

TEST_F(SamEvalCli, JsonCountsInBothEdgeModes) {
    auto r = run_tool("sam-eval", pred_moved + " " + gt + " --json");
    ASSERT_EQ(r.rc, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["edge_mode"], "end-to-end");
    EXPECT_EQ(j["total"]["A"]["tp"], 11);
    EXPECT_EQ(j["total"]["A"]["predicted"], 12);
    EXPECT_EQ(j["total"]["B"]["tp"], test::lattice_edges - 8);
    EXPECT_EQ(j["maps"][0]["name"], "gt");
    EXPECT_EQ(j["maps"][0]["radius"], 20.0);
    r = run_tool("sam-eval", pred_moved + " " + gt + " --json --edges paper");
    ASSERT_EQ(r.rc, 0) << r.err;
    j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["edge_mode"], "paper");
    EXPECT_EQ(j["total"]["B"]["tp"], test::lattice_edges);
    // A wider radius matches the moved node again.
    r = run_tool("sam-eval", pred_moved + " " + gt + " --json --radius 22");
    j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["total"]["A"]["tp"], 12);
}

TEST_F(SamEvalCli, ThresholdsExitThree) {
    // A recall 11/12 = 0.917; B recall 30/38 = 0.789.
    auto r = run_tool("sam-eval", pred_moved + " " + gt + " --min-recall A=0.9 --min-precision A=0.9");
    EXPECT_EQ(r.rc, 0) << r.err;
    r = run_tool("sam-eval", pred_moved + " " + gt + " --min-recall A=0.95,B=0.5");
    EXPECT_EQ(r.rc, 3);
    EXPECT_NE(r.out.find("TOTAL"), std::string::npos);  // the report is still written
    EXPECT_NE(r.err.find("threshold missed: (A) nodes recall 0.917 < 0.950"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("(B)"), std::string::npos) << r.err;
    r = run_tool("sam-eval", pred_moved + " " + gt + " --min-f1 C=0.9 --json");
    EXPECT_EQ(r.rc, 3);
    EXPECT_EQ(nlohmann::json::parse(r.out)["thresholds"]["passed"], false);
}

TEST_F(SamEvalCli, StdinForOneInput) {
    const auto r = run_tool("sam-eval", "- " + gt + " --json", test::slurp(pred_moved));
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["total"]["A"]["tp"], 11);
}

TEST_F(SamEvalCli, Manifest) {
    std::filesystem::create_directories(dir / "sub");
    io::write_graphml(test::lattice_sam(), (dir / "sub" / "b.graphml").string());
    test::write_text(dir / "list.csv",
                     "pred,gt\n"
                     "# the moved copy\n"
                     "moved.graphml, gt.graphml, moved one\n"
                     "\n"
                     "sub/b.graphml gt.graphml\n");
    auto r = run_tool("sam-eval", "--manifest " + (dir / "list.csv").string() + " --json");
    ASSERT_EQ(r.rc, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["maps"].size(), 2u);
    EXPECT_EQ(j["maps"][0]["name"], "moved one");
    EXPECT_EQ(j["total"]["A"]["tp"], 23);
    EXPECT_EQ(j["total"]["A"]["annotated"], 24);
    // Pairs on the command line come first, then the manifest's.
    r = run_tool("sam-eval", gt + " " + gt + " --manifest " + (dir / "list.csv").string() + " --json");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["maps"].size(), 3u);
    // From stdin, paths are relative to the working directory: give absolute ones.
    r = run_tool("sam-eval", "--manifest - --json", pred_moved + "," + gt + "\n");
    ASSERT_EQ(r.rc, 0) << r.err;

    test::write_text(dir / "bad.csv", "moved.graphml,gt.graphml\n\njust-one-field\n");
    r = run_tool("sam-eval", "--manifest " + (dir / "bad.csv").string());
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("bad.csv:3"), std::string::npos) << r.err;
    test::write_text(dir / "empty.csv", "# nothing\n");
    r = run_tool("sam-eval", "--manifest " + (dir / "empty.csv").string());
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("no pairs"), std::string::npos) << r.err;
}

TEST_F(SamEvalCli, BadInputNamesTheFile) {
    const std::string missing = (dir / "nope.graphml").string();
    auto r = run_tool("sam-eval", gt + " " + missing);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());

    const auto bad = dir / "bad.graphml";
    test::write_text(bad, "<?xml version=\"1.0\"?>\n<graphml>\n<graph edgedefault=\"directed\">\n<node id=\"a\">\n</graph>\n");
    r = run_tool("sam-eval", bad.string() + " " + gt);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());

    r = run_tool("sam-eval", "--manifest " + missing);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
}

}  // namespace
}  // namespace sam
