// CLI tests of sam-annotate draw: outputs, determinism, diff, exit codes, no partial output.
#include <filesystem>

#include <expat.h>
#include <gtest/gtest.h>

#include "../cli/tool_runner.hpp"
#include "../io/test_util.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"

namespace sam {
namespace {

using test::run_tool;

const std::string example_dir = std::string(test::source_dir) + "/examples/cross";
const std::string map_png = example_dir + "/cross.png";

bool well_formed_xml(const std::string& text) {
    XML_Parser p = XML_ParserCreate(nullptr);
    const bool ok = XML_Parse(p, text.data(), static_cast<int>(text.size()), 1) == XML_STATUS_OK;
    XML_ParserFree(p);
    return ok;
}

class DrawCli : public ::testing::Test {
protected:
    void SetUp() override {
        dir = test::scratch_dir(std::string("draw_cli_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        sam = (dir / "cross.graphml").string();
        const auto r = run_tool("sam-annotate", "import " + example_dir + "/cross_graph.json --type sketch -o " + sam);
        ASSERT_EQ(r.rc, 0) << r.err;
    }
    std::size_t files() const {
        std::size_t n = 0;
        for ([[maybe_unused]] const auto& f : std::filesystem::directory_iterator(dir)) ++n;
        return n;
    }
    std::filesystem::path dir;
    std::string sam;
};

TEST_F(DrawCli, PngHasTheMapSizeAndIsDeterministic) {
    const std::string out = (dir / "a.png").string(), again = (dir / "b.png").string();
    auto r = run_tool("sam-annotate", "draw " + map_png + " " + sam + " -o " + out);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_TRUE(r.out.empty());
    EXPECT_TRUE(r.err.empty()) << r.err;
    const auto map = io::image_size(map_png), pic = io::image_size(out);
    EXPECT_EQ(pic.width, map.width);
    EXPECT_EQ(pic.height, map.height);
    ASSERT_EQ(run_tool("sam-annotate", "draw " + map_png + " " + sam + " -o " + again).rc, 0);
    EXPECT_EQ(test::slurp(out), test::slurp(again));
    // --scale changes the size.
    r = run_tool("sam-annotate", "draw " + map_png + " " + sam + " -o " + (dir / "c.png").string() + " --scale 1.5");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(io::image_size((dir / "c.png").string()).width, static_cast<int>(std::lround(map.width * 1.5)));
}

TEST_F(DrawCli, SvgAndStdout) {
    const std::string out = (dir / "a.svg").string();
    auto r = run_tool("sam-annotate", "draw " + map_png + " " + sam + " -o " + out + " --labels");
    ASSERT_EQ(r.rc, 0) << r.err;
    const std::string svg = test::slurp(out);
    EXPECT_TRUE(well_formed_xml(svg));
    EXPECT_NE(svg.find("<svg"), std::string::npos);
    EXPECT_NE(svg.find("cross.graphml"), std::string::npos);  // default legend title
    r = run_tool("sam-annotate", "draw " + map_png + " " + sam);  // default -o -: PNG on stdout
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(r.out.substr(0, 4), "\x89PNG");
    r = run_tool("sam-annotate", "draw " + map_png + " - --format svg", test::slurp(sam));  // SAM from stdin
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_TRUE(well_formed_xml(r.out));
}

TEST_F(DrawCli, Diff) {
    // A perturbed copy: one node moved beyond the radius.
    Sam pred = io::read_graphml(sam);
    pred.node(0).x += 40;
    const std::string p = (dir / "pred.graphml").string();
    io::write_graphml(pred, p);
    const std::string out = (dir / "diff.svg").string();
    auto r = run_tool("sam-annotate", "draw " + map_png + " " + p + " --diff " + sam + " -o " + out);
    ASSERT_EQ(r.rc, 0) << r.err;
    const std::string svg = test::slurp(out);
    EXPECT_TRUE(well_formed_xml(svg));
    // The title says which file is the prediction and which the truth.
    EXPECT_NE(svg.find("prediction: pred.graphml  truth: cross.graphml"), std::string::npos);
    EXPECT_NE(svg.find(">missed<"), std::string::npos);
    r = run_tool("sam-annotate", "draw " + map_png + " " + p + " --diff " + sam + " --radius 50 --edges paper -o " +
                                     (dir / "diff.png").string());
    ASSERT_EQ(r.rc, 0) << r.err;
    // The map's height; wider by the legend's margin when the map is small.
    EXPECT_EQ(io::image_size((dir / "diff.png").string()).height, io::image_size(map_png).height);
    EXPECT_GE(io::image_size((dir / "diff.png").string()).width, io::image_size(map_png).width);
    // Prediction and truth of the same name: their folders tell them apart.
    std::filesystem::create_directories(dir / "run");
    const std::string same = (dir / "run" / "cross.graphml").string();
    io::write_graphml(pred, same);
    r = run_tool("sam-annotate", "draw " + map_png + " " + same + " --diff " + sam + " -o " + (dir / "same.svg").string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(test::slurp((dir / "same.svg").string()).find("prediction: run/cross.graphml  truth: "), std::string::npos);
}

TEST_F(DrawCli, UsageErrors) {
    EXPECT_EQ(run_tool("sam-annotate", "draw --help").rc, 0);
    EXPECT_EQ(run_tool("sam-annotate", "draw " + map_png).rc, 2);
    EXPECT_EQ(run_tool("sam-annotate", "draw " + map_png + " " + sam + " -o " + (dir / "x.jpg").string()).rc, 2);
    EXPECT_EQ(run_tool("sam-annotate", "draw " + map_png + " " + sam + " -o " + (dir / "x.png").string() + " --format svg").rc, 2);
    EXPECT_EQ(run_tool("sam-annotate", "draw " + map_png + " " + sam + " --radius 30").rc, 2);
    EXPECT_EQ(run_tool("sam-annotate", "draw " + map_png + " " + sam + " --scale 0").rc, 2);
    EXPECT_EQ(run_tool("sam-annotate", "draw " + map_png + " " + sam + " --fade 2").rc, 2);
    EXPECT_EQ(run_tool("sam-annotate", "draw - - ").rc, 2);
    EXPECT_EQ(files(), 1u);  // only the SAM
}

TEST_F(DrawCli, BadInputNamesTheFileAndLeavesNothing) {
    const std::string out = (dir / "out.png").string();
    const std::string missing = (dir / "missing.png").string();
    auto r = run_tool("sam-annotate", "draw " + missing + " " + sam + " -o " + out);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;

    const auto bad = dir / "bad.graphml";
    test::write_text(bad, "<?xml version=\"1.0\"?>\n<graphml>\n<graph>\n<node id=\"a\">\n</graphml>\n");
    r = run_tool("sam-annotate", "draw " + map_png + " " + bad.string() + " -o " + out);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;

    // A truncated map image.
    const std::string png = test::slurp(map_png);
    const auto cut = dir / "cut.png";
    test::write_text(cut, png.substr(0, png.size() / 2));
    r = run_tool("sam-annotate", "draw " + cut.string() + " " + sam + " -o " + out);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("cut.png"), std::string::npos) << r.err;

    // The wrong map for this SAM (another size): refused unless --ignore-size.
    Sam big = io::read_graphml(sam);
    big.props().image_width = 1234;
    const auto other = dir / "other.graphml";
    io::write_graphml(big, other.string());
    r = run_tool("sam-annotate", "draw " + map_png + " " + other.string() + " -o " + out);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("1234"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
    for (const auto& f : std::filesystem::directory_iterator(dir)) EXPECT_EQ(f.path().string().find(".tmp"), std::string::npos) << f.path();

    r = run_tool("sam-annotate", "draw " + map_png + " " + other.string() + " -o " + out + " --ignore-size");
    EXPECT_EQ(r.rc, 0) << r.err;
    // An existing output is not replaced without --overwrite.
    const std::string before = test::slurp(out);
    r = run_tool("sam-annotate", "draw " + map_png + " " + sam + " -o " + out + " --scale 2");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;
    EXPECT_EQ(test::slurp(out), before);
    EXPECT_EQ(run_tool("sam-annotate", "draw " + map_png + " " + sam + " -o " + out + " --scale 2 --overwrite").rc, 0);
    EXPECT_NE(test::slurp(out), before);
}

}  // namespace
}  // namespace sam
