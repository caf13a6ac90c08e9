// CLI tests of sam-annotate import / export / validate: exit codes, stdout/stderr, no partial output.
#include <filesystem>

#include <gtest/gtest.h>

#include "../io/test_util.hpp"
#include "sam/io/graphml.hpp"
#include "tool_runner.hpp"

namespace sam {
namespace {

using test::run_tool;

const std::string example = std::string(test::source_dir) + "/examples/cross/cross_graph.json";

TEST(SamAnnotateCli, HelpAndUsageErrors) {
    auto r = run_tool("sam-annotate", "--help");
    EXPECT_EQ(r.rc, 0);
    EXPECT_NE(r.out.find("import"), std::string::npos);
    EXPECT_EQ(run_tool("sam-annotate", "import --help").rc, 0);
    r = run_tool("sam-annotate", "");
    EXPECT_EQ(r.rc, 2);
    EXPECT_TRUE(r.out.empty());
    EXPECT_EQ(run_tool("sam-annotate", "frobnicate").rc, 2);
    EXPECT_EQ(run_tool("sam-annotate", "import").rc, 2);
    EXPECT_EQ(run_tool("sam-annotate", "import " + example + " --type moon").rc, 2);
    r = run_tool("sam-annotate", "--version");
    EXPECT_EQ(r.rc, 0);
    EXPECT_NE(r.out.find("0.1.0"), std::string::npos);
}

TEST(SamAnnotateCli, ImportToStdoutValidatesAndExportsBack) {
    auto r = run_tool("sam-annotate", "import " + example);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    const Sam sam = io::parse_graphml(r.out);
    EXPECT_EQ(sam.num_nodes(), 8u);
    EXPECT_EQ(sam.num_edges(), 20u);
    EXPECT_EQ(sam.props().image, "cross.png");
    EXPECT_EQ(sam.props().image_height, 400);

    const auto v = run_tool("sam-annotate", "validate -", r.out);
    EXPECT_EQ(v.rc, 0) << v.out << v.err;
    EXPECT_NE(v.out.find("valid: 0 error(s)"), std::string::npos) << v.out;

    const auto e = run_tool("sam-annotate", "export -", r.out);
    ASSERT_EQ(e.rc, 0) << e.err;
    const auto back = run_tool("sam-annotate", "import - --height 400 --width 600 --image " +
                                                    std::string(test::source_dir) + "/examples/cross/cross.png", e.out);
    ASSERT_EQ(back.rc, 0) << back.err;
    // Same graph text except provenance-free fields: the whole document matches.
    EXPECT_EQ(back.out, r.out);
}

TEST(SamAnnotateCli, ValidateExitsOneOnInvalidSam) {
    const std::string text = R"(<?xml version="1.0"?>
<graphml xmlns="http://graphml.graphdrawing.org/xmlns">
<key id="x" for="node" attr.name="x" attr.type="double"/>
<key id="y" for="node" attr.name="y" attr.type="double"/>
<key id="k" for="node" attr.name="kind" attr.type="string"/>
<key id="b" for="edge" attr.name="behaviour" attr.type="string"/>
<graph edgedefault="directed">
<node id="a"><data key="x">1</data><data key="y">1</data></node>
<node id="d"><data key="x">5</data><data key="y">1</data><data key="k">destination</data></node>
<edge source="a" target="d"><data key="b">go-forward</data></edge>
</graph></graphml>)";
    auto r = run_tool("sam-annotate", "validate -", text);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.out.find("destination-out-degree"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("missing-reverse"), std::string::npos) << r.out;
    r = run_tool("sam-annotate", "validate --json -", text);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.out.find("\"valid\": false"), std::string::npos) << r.out;
}

TEST(SamAnnotateCli, BadInputNamesTheFileAndLeavesNoOutput) {
    const auto dir = test::scratch_dir("cli_bad_input");
    const auto out = (dir / "out.graphml").string();

    auto r = run_tool("sam-annotate", "import " + (dir / "missing_graph.json").string() + " --height 10 -o " + out);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("missing_graph.json"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));

    test::write_text(dir / "bad_graph.json", "{\"graph_node_pos\": [[1, 2]");
    r = run_tool("sam-annotate", "import " + (dir / "bad_graph.json").string() + " --height 10 -o " + out);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("bad_graph.json"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("malformed JSON"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);  // no temp files left

    // Truncated image given for the size.
    test::write_text(dir / "cut.png", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16));
    r = run_tool("sam-annotate", "import " + example + " --image " + (dir / "cut.png").string() + " -o " + out);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("cut.png"), std::string::npos) << r.err;

    test::write_text(dir / "bad.graphml", "<graphml><graph edgedefault=\"directed\"><node id=\"a\">");
    r = run_tool("sam-annotate", "validate " + (dir / "bad.graphml").string());
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("bad.graphml:1"), std::string::npos) << r.err;

    r = run_tool("sam-annotate", "export " + (dir / "bad.graphml").string() + " -o " + (dir / "x.json").string());
    EXPECT_EQ(r.rc, 1);
    EXPECT_FALSE(std::filesystem::exists(dir / "x.json"));

    r = run_tool("sam-annotate", "validate -", "");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("<stdin>"), std::string::npos) << r.err;
}

TEST(SamAnnotateCli, OverwriteIsExplicit) {
    const auto dir = test::scratch_dir("cli_overwrite");
    const auto out = (dir / "out.graphml").string();
    ASSERT_EQ(run_tool("sam-annotate", "import " + example + " -o " + out).rc, 0);
    auto r = run_tool("sam-annotate", "import " + example + " -o " + out);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;
    EXPECT_EQ(run_tool("sam-annotate", "import " + example + " -o " + out + " --overwrite").rc, 0);
}

}  // namespace
}  // namespace sam

namespace sam {
namespace {

TEST(SamAnnotateCli, EditAppliesEditsAndRejectsUnknownIds) {
    const auto imported = test::run_tool("sam-annotate", "import " + example);
    ASSERT_EQ(imported.rc, 0);
    auto r = test::run_tool("sam-annotate",
                            "edit - --remove-node n7 --add-node x=destination,300,390 --add-edge x:n3=go-forward "
                            "--set-behaviour n0:n2=go-forward --bidirectional",
                            imported.out);
    ASSERT_EQ(r.rc, 0) << r.err;
    const Sam sam = io::parse_graphml(r.out);
    EXPECT_EQ(sam.num_nodes(), 8u);
    ASSERT_TRUE(sam.find_node("x"));
    EXPECT_TRUE(sam.find_edge(*sam.find_node("x"), *sam.find_node("n3")));
    EXPECT_TRUE(sam.find_edge(*sam.find_node("n3"), *sam.find_node("x")));  // from --bidirectional
    EXPECT_EQ(sam.edge(*sam.find_edge(*sam.find_node("n0"), *sam.find_node("n2"))).behaviour, 1);

    r = test::run_tool("sam-annotate", "edit - --remove-node nope", imported.out);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("node 'nope' does not exist"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
    r = test::run_tool("sam-annotate", "edit - --remove-edge n0:n7", imported.out);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("edge n0 -> n7 does not exist"), std::string::npos) << r.err;
    r = test::run_tool("sam-annotate", "edit - --set-behaviour n0:n1=jump", imported.out);
    EXPECT_EQ(r.rc, 2);
    // What the validator would reject never reaches the output: non-finite positions, loops,
    // ids the edit syntax cannot name.
    for (const char* bad : {"--add-node x=changepoint,nan,1", "--add-node x=changepoint,1,inf", "--move n0=nan,3",
                            "--add-edge n0:n0=go-forward", "--add-node a:b=changepoint,1,1", "--add-node a,b=changepoint,1,1",
                            "--add-node =changepoint,1,1"}) {
        r = test::run_tool("sam-annotate", std::string("edit - ") + bad, imported.out);
        EXPECT_EQ(r.rc, 2) << bad << ": " << r.err;
        EXPECT_TRUE(r.out.empty()) << bad;
    }
}

}  // namespace
}  // namespace sam
