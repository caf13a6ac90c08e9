// io::list_maps / load_map: the one reader of annotated-map sources for both trainers, with a
// per-map scale (training data at another ground resolution, resampled to the model's).
#include "sam/io/map_list.hpp"

#include <filesystem>

#include <gtest/gtest.h>

#include "sam/error.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"
#include "test_util.hpp"

namespace sam {
namespace {

namespace fs = std::filesystem;

// A 400 x 200 map with two changepoints and a destination, written as DIR/NAME.png + .graphml.
void write_map(const fs::path& dir, const std::string& name) {
    io::write_image(cv::Mat(200, 400, CV_8UC3, cv::Scalar(255, 255, 255)), (dir / (name + ".png")).string());
    Sam sam;
    sam.props().image = name + ".png";
    sam.props().image_width = 400;
    sam.props().image_height = 200;
    sam.props().map_type = "satellite";
    const auto a = sam.add_node(NodeKind::changepoint, 0.0, 0.0, "a");
    const auto b = sam.add_node(NodeKind::changepoint, 399.0, 199.0, "b");
    sam.add_node(NodeKind::destination, 101.5, 51.5, "d");
    sam.add_edge(a, b, 1, 0);
    sam.add_edge(b, a, 1, 0);
    io::write_graphml(sam, (dir / (name + ".graphml")).string());
}

TEST(MapList, FolderCsvAndJsonNameTheSameMaps) {
    const auto dir = test::scratch_dir("map_list_forms");
    write_map(dir, "m1");
    write_map(dir, "m0");
    const auto folder = io::list_maps(dir.string());
    ASSERT_EQ(folder.size(), 2u);
    EXPECT_EQ(fs::path(folder[0].image).filename(), "m0.png");
    EXPECT_EQ(folder[0].scale, 1.0);
    test::write_text(dir / "plain.csv", "# two maps\nm0.png,m0.graphml\nm1.png,m1.graphml,ignored\n");
    test::write_text(dir / "synth.csv", "image,graphml,seed,type\nm0.png,m0.graphml,7,sketch\n");
    test::write_text(dir / "list.json", R"({"maps": [{"image": "m0.png", "graphml": "m0.graphml"}]})");
    const auto plain = io::list_maps((dir / "plain.csv").string());
    ASSERT_EQ(plain.size(), 2u);
    EXPECT_EQ(plain[1].graph, (dir / "m1.graphml").string());
    const auto synth = io::list_maps((dir / "synth.csv").string());
    ASSERT_EQ(synth.size(), 1u);
    EXPECT_EQ(synth[0].type, "sketch");
    EXPECT_EQ(synth[0].image, (dir / "m0.png").string());
    EXPECT_EQ(io::list_maps((dir / "list.json").string()).at(0).graph, (dir / "m0.graphml").string());
}

TEST(MapList, ScaleResamplesTheImageAndTheNodesTogether) {
    const auto dir = test::scratch_dir("map_list_scale");
    write_map(dir, "m");
    test::write_text(dir / "a.csv", "graph,scale,image\nm.graphml,0.25,m.png\n");
    test::write_text(dir / "a.json", R"([{"image": "m.png", "graph": "m.graphml", "scale": 0.25}])");
    for (const char* manifest : {"a.csv", "a.json"}) {
        const auto entries = io::list_maps((dir / manifest).string());
        ASSERT_EQ(entries.size(), 1u) << manifest;
        EXPECT_EQ(entries[0].scale, 0.25);
        const auto m = io::load_map(entries[0]);
        EXPECT_EQ(m.name, "m");
        EXPECT_EQ(m.image.cols, 100);
        EXPECT_EQ(m.image.rows, 50);
        EXPECT_EQ(m.sam.props().image_width, 100);
        EXPECT_EQ(m.sam.props().image_height, 50);
        // Pixel centres map to pixel centres: the corner pixels' centres stay inside the corner pixels.
        const auto& a = m.sam.node(*m.sam.find_node("a"));
        const auto& b = m.sam.node(*m.sam.find_node("b"));
        const auto& d = m.sam.node(*m.sam.find_node("d"));
        EXPECT_DOUBLE_EQ(a.x, -0.375);
        EXPECT_DOUBLE_EQ(b.x, 99.375);
        EXPECT_DOUBLE_EQ(b.y, 49.375);
        EXPECT_DOUBLE_EQ(d.x, 25.0);
        EXPECT_DOUBLE_EQ(d.y, 12.5);
        EXPECT_EQ(m.sam.num_edges(), 2u);
    }
}

TEST(MapList, ScaledPositionsRoundTrip) {
    for (double f : {0.25, 1.0 / 3.0, 2.0, 4.0}) {
        const cv::Point2d p(12.25, 301.5);
        const auto q = io::from_scaled(io::to_scaled(p, f), f);
        EXPECT_NEAR(q.x, p.x, 1e-12);
        EXPECT_NEAR(q.y, p.y, 1e-12);
    }
    const cv::Mat img(10, 30, CV_8UC3, cv::Scalar(9, 9, 9));
    EXPECT_EQ(io::resample(img, 1.0).data, img.data);  // no copy at scale 1
    EXPECT_EQ(io::resample(img, 2.0).size(), cv::Size(60, 20));
    EXPECT_EQ(io::resample(img, 0.5).size(), cv::Size(15, 5));
}

TEST(MapList, BadManifestsNameTheLine) {
    const auto dir = test::scratch_dir("map_list_bad");
    write_map(dir, "m");
    auto fault = [&](const std::string& file, const std::string& text) {
        test::write_text(dir / file, text);
        try {
            io::list_maps((dir / file).string());
        } catch (const FormatError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(fault("s.csv", "image,graph,scale\nm.png,m.graphml,-1\n").find("s.csv:2"), std::string::npos);
    EXPECT_NE(fault("n.csv", "image,graph,scale\nm.png,m.graphml,nan\n").find("not a positive number"), std::string::npos);
    EXPECT_NE(fault("x.csv", "image,graph,scale\nm.png,m.graphml,0.5x\n").find("0.5x"), std::string::npos);
    EXPECT_NE(fault("g.csv", "image,seed\nm.png,1\n").find("no 'graph'"), std::string::npos);
    EXPECT_NE(fault("one.csv", "m.png\n").find("expected 'image,graph'"), std::string::npos);
    EXPECT_NE(fault("e.csv", "# nothing\n").find("lists no maps"), std::string::npos);
    EXPECT_NE(fault("j.json", R"([{"image": "m.png", "graph": "m.graphml", "scale": "big"}])").find("map 1"),
              std::string::npos);
    EXPECT_NE(fault("k.json", R"([{"image": 3, "graph": "m.graphml"}])").find("\"image\" is not a string"),
              std::string::npos);
    EXPECT_THROW(io::list_maps(test::scratch_dir("map_list_empty").string()), IoError);
}

}  // namespace
}  // namespace sam
