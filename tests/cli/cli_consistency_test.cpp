// The conventions every tool shares (issue 13), run on the built binaries: -q/-v anywhere on the
// command line, after a subcommand too; one exit code (1) and one message for an output that
// exists without --overwrite, given before any work. sam-read and sam-train-export (LibTorch)
// are covered in tests/nodes/cli_test.cpp and tests/train/cli_test.cpp.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "../io/test_util.hpp"
#include "tool_runner.hpp"

namespace sam {
namespace {

namespace fs = std::filesystem;
using test::run_tool;

const std::string example = std::string(test::source_dir) + "/examples/cross/cross_graph.json";
const std::string cross_png = std::string(test::source_dir) + "/examples/cross/cross.png";
const std::string exists_message = ": exists (use --overwrite to replace it)";

// The example as GraphML, in a folder of this test's own (ctest runs the cases side by side).
struct Files {
    std::string name;
    fs::path dir;
    std::string sam;
    explicit Files(std::string n) : name(std::move(n)), dir(test::scratch_dir(name)), sam((dir / "cross.graphml").string()) {
        const auto r = run_tool("sam-annotate", "import " + example + " -o " + sam + " --overwrite", {}, name);
        EXPECT_EQ(r.rc, 0) << r.err;
    }
};

TEST(CliConsistency, QuietAndVerboseAfterASubcommand) {
    const Files f("cli_consistency_options");
    // validate prints its report on stdout and, with -v, nothing else changes: -q/-v are parsed,
    // wherever they stand.
    for (const std::string& args : {"-q validate " + f.sam, "validate -q " + f.sam, "validate " + f.sam + " -q",
                                    "validate -v " + f.sam, "validate " + f.sam + " --quiet --json"}) {
        const auto r = run_tool("sam-annotate", args, {}, f.name);
        EXPECT_EQ(r.rc, 0) << args << ": " << r.err;
        EXPECT_EQ(r.err.find("usage error"), std::string::npos) << args << ": " << r.err;
    }
    // -v after the subcommand really is the root's -v: import logs its counts at -v only.
    auto r = run_tool("sam-annotate", "import " + example + " -v", {}, f.name);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.err.find("imported 8 nodes"), std::string::npos) << r.err;
    r = run_tool("sam-annotate", "import -q " + example, {}, f.name);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    // Unknown options stay usage errors, before or after the subcommand.
    EXPECT_EQ(run_tool("sam-annotate", "validate " + f.sam + " --bogus", {}, f.name).rc, 2);
    EXPECT_EQ(run_tool("sam-annotate", "--bogus validate " + f.sam, {}, f.name).rc, 2);

    r = run_tool("sam-nav", "plan " + f.sam + " --from n4 --to n5 -q", {}, f.name);
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_FALSE(r.out.empty());
    EXPECT_EQ(run_tool("sam-nav", "plan -v " + f.sam + " --from n4 --to n5", {}, f.name).rc, 0);
    EXPECT_EQ(run_tool("sam-eval", f.sam + " -q " + f.sam + " -v", {}, f.name).rc, 0);
    r = run_tool("sam-synth", "--type sketch --seed 1 --size 300 -q --out " + (f.dir / "synth").string(), {}, f.name);
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
}

// An existing output without --overwrite: exit 1 and the same words in every tool, before the
// inputs are read (the input here is missing: that error would come first otherwise).
TEST(CliConsistency, AnExistingOutputIsExitOneEverywhere) {
    const Files f("cli_consistency_exists");
    const std::string taken = (f.dir / "taken.out").string();
    const std::string missing = (f.dir / "missing.graphml").string();
    for (const std::string& args :
         {"import " + missing + " -o " + taken, "export " + missing + " -o " + taken,
          "draw " + cross_png + " " + missing + " -o " + taken + ".png", "from-mask " + cross_png + " " + missing + " -o " + taken,
          "export-geo " + missing + " --layer nodes -o " + taken, "edit " + missing + " --bidirectional -o " + taken,
          "edit " + cross_png + " " + f.sam + " --serve -o " + taken, "osm " + missing + " " + cross_png + " -o " + taken}) {
        std::ofstream(taken) << "mine";
        std::ofstream(taken + ".png") << "mine";
        const auto r = run_tool("sam-annotate", args, {}, f.name);
        EXPECT_EQ(r.rc, 1) << args << ": " << r.err;
        EXPECT_NE(r.err.find(exists_message), std::string::npos) << args << ": " << r.err;
        EXPECT_EQ(r.err.find("missing.graphml"), std::string::npos) << args << ": checked after the input: " << r.err;
        EXPECT_EQ(test::slurp(taken), "mine") << args;
    }
    // A folder that does not exist fails as early, naming the output.
    auto r = run_tool("sam-annotate", "import " + missing + " -o " + (f.dir / "no" / "such" / "out.graphml").string(), {}, f.name);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("missing.graphml"), std::string::npos) << r.err;

    // sam-synth: a complete dataset (a manifest) is an output that exists.
    const std::string out = (f.dir / "synth").string();
    ASSERT_EQ(run_tool("sam-synth", "--type sketch --seed 1 --size 300 --out " + out, {}, f.name).rc, 0);
    r = run_tool("sam-synth", "--type sketch --seed 1 --size 300 --out " + out, {}, f.name);
    EXPECT_EQ(r.rc, 1) << r.err;
    EXPECT_NE(r.err.find("manifest.csv" + exists_message), std::string::npos) << r.err;
}

}  // namespace
}  // namespace sam
