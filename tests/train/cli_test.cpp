// sam-train-export as a command: usage errors, bad model files, and `tune` (re-tuning a node
// model's threshold and cluster radius on other maps, with test-time views) keeping the weights.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <unistd.h>

#include "sam/nodes/node_model.hpp"
#include "sam_test_paths.hpp"

namespace fs = std::filesystem;

namespace {
struct SamTrainExport : ::testing::Test {
    fs::path dir = fs::temp_directory_path() / ("sam_train_export_cli_test_" + std::to_string(::getpid()));
    std::string tool = std::string(sam::test::tools_dir) + "/sam-train-export/sam-train-export";
    std::string synth = std::string(sam::test::tools_dir) + "/sam-synth/sam-synth";
    void SetUp() override {
        fs::create_directories(dir);
        torch::manual_seed(2);
        sam::nodes::NodeModel m;
        sam::nodes::NodeNetOptions o;
        o.encoder.width_mult(0.35);
        m.net = sam::nodes::NodeNet(o);
        m.params = sam::nodes::NodeModelParams::defaults_for("sketch");
        m.params.threshold = 0.42;
        m.save((dir / "m.pt").string());
        ASSERT_EQ(std::system((synth + " -t sketch -s 7 -n 2 -o " + (dir / "maps").string() + " > /dev/null 2>&1").c_str()), 0);
    }
    void TearDown() override { fs::remove_all(dir); }
    int run(const std::string& args) {
        return WEXITSTATUS(std::system((tool + " " + args + " 2> " + (dir / "err.txt").string()).c_str()));
    }
    std::string err() const {
        std::ifstream in(dir / "err.txt");
        std::stringstream s;
        s << in.rdbuf();
        return s.str();
    }
};
}  // namespace

TEST_F(SamTrainExport, TuneKeepsTheWeightsAndStoresViews) {
    const auto d = dir.string();
    ASSERT_EQ(run("tune " + d + "/m.pt --val " + d + "/maps --views 4 --threads 1 -o " + d + "/t.pt"), 0) << err();
    auto a = sam::nodes::NodeModel::load(d + "/m.pt");
    auto b = sam::nodes::NodeModel::load(d + "/t.pt");
    EXPECT_EQ(b.params.views, 4);
    EXPECT_EQ(b.card["validation"]["views"], 4);
    EXPECT_EQ(b.card["validation"]["maps"].size(), 2u);
    EXPECT_TRUE(b.card["validation"]["tuned"].get<bool>());
    EXPECT_EQ(b.params.threshold, b.card["validation"]["threshold"].get<double>());
    auto pa = a.net->named_parameters(true);
    for (const auto& p : b.net->named_parameters(true)) EXPECT_TRUE(torch::equal(p.value(), pa[p.key()])) << p.key();
    // --no-tune only validates: the threshold stays, the old validation is kept beside the new.
    ASSERT_EQ(run("tune " + d + "/t.pt --val " + d + "/maps --no-tune --views 1 --threads 1 -o " + d + "/v.pt"), 0) << err();
    auto c = sam::nodes::NodeModel::load(d + "/v.pt");
    EXPECT_EQ(c.params.threshold, b.params.threshold);
    EXPECT_EQ(c.params.views, 1);
    EXPECT_FALSE(c.card["validation"]["tuned"].get<bool>());
    EXPECT_EQ(c.card["previous_validation"]["views"], 4);
    // --threshold / --cluster-radius set the parameters (chosen by another criterion), record
    // how, and only validate at them.
    ASSERT_EQ(run("tune " + d + "/t.pt --val " + d + "/maps --threshold 0.77 --cluster-radius 9 --chosen-by 'whole read' --threads 1 -o " +
                  d + "/s.pt"),
              0)
        << err();
    auto e = sam::nodes::NodeModel::load(d + "/s.pt");
    EXPECT_EQ(e.params.threshold, 0.77);
    EXPECT_EQ(e.params.cluster_radius, 9);
    EXPECT_EQ(e.card["validation"]["threshold"].get<double>(), 0.77);
    EXPECT_FALSE(e.card["validation"]["tuned"].get<bool>());
    EXPECT_EQ(e.card["parameters_chosen"]["by"], "whole read");
    EXPECT_EQ(run("tune " + d + "/t.pt --val " + d + "/maps --chosen-by x -o " + d + "/y.pt"), 2);  // nothing chosen
    EXPECT_EQ(run("tune " + d + "/t.pt --val " + d + "/maps --threshold 1.5 -o " + d + "/y.pt"), 2);
}

TEST_F(SamTrainExport, ErrorsAndUsage) {
    const auto d = dir.string();
    std::ofstream(d + "/bad.pt") << "not a model";
    EXPECT_EQ(run("tune " + d + "/bad.pt --val " + d + "/maps -o " + d + "/x.pt"), 1);
    EXPECT_NE(err().find("bad.pt"), std::string::npos) << err();
    EXPECT_FALSE(fs::exists(dir / "x.pt"));
    EXPECT_EQ(run("tune " + d + "/m.pt --val " + d + "/missing -o " + d + "/x.pt"), 1);
    EXPECT_FALSE(fs::exists(dir / "x.pt"));
    EXPECT_EQ(run("tune " + d + "/m.pt --val " + d + "/maps --views 3 -o " + d + "/x.pt"), 2);
    EXPECT_EQ(run("tune " + d + "/m.pt --val " + d + "/maps -o " + d + "/m.pt"), 1);  // exists, no --overwrite: as in every tool
    EXPECT_NE(err().find("m.pt: exists (use --overwrite to replace it)"), std::string::npos) << err();
    EXPECT_EQ(sam::nodes::NodeModel::load(d + "/m.pt").params.threshold, 0.42);
    EXPECT_EQ(run("node --type sketch -o " + d + "/x.pt"), 2);  // no --data
    EXPECT_EQ(run("node --type boat --data " + d + "/maps -o " + d + "/x.pt"), 2);
    EXPECT_EQ(run("node --type sketch --data " + d + "/maps --views 5 -o " + d + "/x.pt"), 2);
    EXPECT_EQ(run(""), 2);  // a subcommand is required
    EXPECT_EQ(run("--bogus"), 2);
    EXPECT_EQ(run("--help > /dev/null"), 0);
    EXPECT_EQ(run("tune --help > /dev/null"), 0);
}

// An existing output is exit 1 in every subcommand, said before any data or model is read (the
// inputs named here do not exist); -q/-v go after the subcommand too; --threads defaults to the
// machine's cores.
TEST_F(SamTrainExport, CommonConventions) {
    const auto d = dir.string();
    std::ofstream(dir / "taken.pt") << "mine";
    const std::string taken = " -o " + d + "/taken.pt";
    for (const std::string& args : {"node --type sketch --data " + d + "/nothing" + taken, "edge --type sketch --data " + d + "/nothing" + taken,
                                    "tune " + d + "/nothing.pt --val " + d + "/nothing" + taken, "gln --worlds 1" + taken,
                                    "tune -q " + d + "/nothing.pt --val " + d + "/nothing" + taken}) {
        EXPECT_EQ(run(args), 1) << args;
        EXPECT_NE(err().find("taken.pt: exists (use --overwrite to replace it)"), std::string::npos) << args << ": " << err();
        EXPECT_EQ(err().find("nothing"), std::string::npos) << args << ": " << err();
    }
    EXPECT_EQ(run("node --type sketch --data " + d + "/nothing -o " + d + "/no/such/folder/m.pt -v"), 1);
    EXPECT_NE(err().find("does not exist"), std::string::npos) << err();
    EXPECT_EQ(err().find("nothing"), std::string::npos) << err();
    ASSERT_EQ(run("tune " + d + "/m.pt --val " + d + "/maps --no-tune -o " + d + "/q.pt -q"), 0) << err();
    EXPECT_EQ(err(), "");
    for (const char* sub : {"node", "edge", "tune", "gln"}) {
        ASSERT_EQ(run(std::string(sub) + " --help > " + d + "/help.txt"), 0) << sub;
        std::ifstream in(dir / "help.txt");
        std::stringstream help;
        help << in.rdbuf();
        const auto at = help.str().find("--threads");
        ASSERT_NE(at, std::string::npos) << sub;
        EXPECT_NE(help.str().find("(default: number of cores)", at), std::string::npos) << sub << ": " << help.str();
    }
}
