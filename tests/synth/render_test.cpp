// Renderings: ground truth on free space, determinism, variety.
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sam/error.hpp"
#include "sam/io/graphml.hpp"
#include "sam/synth/dataset.hpp"
#include "sam/synth/geojson.hpp"

namespace {

using sam::synth::MapType;

class RenderPerType : public ::testing::TestWithParam<MapType> {};
std::string type_name(const ::testing::TestParamInfo<MapType>& info) { return sam::synth::to_string(info.param); }

std::vector<unsigned char> png(const cv::Mat& m) {
    std::vector<unsigned char> buf;
    cv::imencode(".png", m, buf);
    return buf;
}

TEST_P(RenderPerType, GroundTruthOnFreeSpace) {
    int nodes = 0, on_ink = 0;
    for (int seed = 0; seed < 30; ++seed) {
        const auto m = sam::synth::generate_map(GetParam(), static_cast<std::uint64_t>(seed));
        const auto& r = m.rendering;
        ASSERT_EQ(r.free_mask.size(), r.image.size());
        cv::Mat grey;
        cv::cvtColor(r.image, grey, cv::COLOR_BGR2GRAY);
        for (auto v : r.gt.sam.nodes()) {
            const auto& n = r.gt.sam.node(v);
            const int x = static_cast<int>(std::floor(n.x)), y = static_cast<int>(std::floor(n.y));
            ASSERT_TRUE(x >= 0 && y >= 0 && x < r.image.cols && y < r.image.rows) << "seed " << seed << " " << n.id;
            EXPECT_EQ(r.free_mask.at<unsigned char>(y, x), 255) << "seed " << seed << " node " << n.id << " at " << n.x << "," << n.y;
            ++nodes;
            if (grey.at<unsigned char>(y, x) < 128) ++on_ink;
        }
    }
    // The drawing itself: nodes sit on blank paper (floor-plan labels and door arcs may touch
    // a few; satellite roads are dark, so only the mask counts there).
    if (GetParam() != MapType::satellite) {
        EXPECT_LT(on_ink * 20, nodes) << on_ink << " of " << nodes << " nodes on ink";
    }
}

TEST_P(RenderPerType, SameSeedSameBytes) {
    for (std::uint64_t seed : {5u, 123456u}) {
        const auto a = sam::synth::generate_map(GetParam(), seed);
        const auto b = sam::synth::generate_map(GetParam(), seed);
        EXPECT_EQ(png(a.rendering.image), png(b.rendering.image));
        EXPECT_EQ(png(a.rendering.free_mask), png(b.rendering.free_mask));
        EXPECT_EQ(sam::io::to_graphml(a.rendering.gt.sam), sam::io::to_graphml(b.rendering.gt.sam));
        for (const auto l : sam::synth::world_layers)
            EXPECT_EQ(sam::synth::world_to_geojson(a.world, l, &a.rendering.gt),
                      sam::synth::world_to_geojson(b.world, l, &b.rendering.gt));
    }
}

TEST_P(RenderPerType, SeedsDiffer) {
    std::vector<std::vector<unsigned char>> seen;
    for (std::uint64_t seed = 0; seed < 6; ++seed) {
        const auto m = sam::synth::generate_map(GetParam(), seed);
        seen.push_back(png(m.rendering.image));
        for (std::size_t k = 0; k + 1 < seen.size(); ++k) EXPECT_NE(seen[k], seen.back()) << "seeds " << k << " and " << seed;
    }
}

TEST_P(RenderPerType, ImageAboutTheRequestedSize) {
    sam::synth::RenderOptions o;
    o.long_side = 600;
    for (std::uint64_t seed = 0; seed < 5; ++seed) {
        const auto m = sam::synth::generate_map(GetParam(), seed, o);
        const int longer = std::max(m.rendering.image.cols, m.rendering.image.rows);
        EXPECT_GE(longer, 200);
        EXPECT_LE(longer, 600 * 17 / 10);
        EXPECT_EQ(m.rendering.gt.sam.props().image_width, m.rendering.image.cols);
        EXPECT_EQ(m.rendering.gt.sam.props().map_type, sam::synth::to_string(GetParam()));
    }
}

INSTANTIATE_TEST_SUITE_P(Synth, RenderPerType, ::testing::Values(MapType::floorplan, MapType::sketch, MapType::satellite), type_name);

TEST(Render, FloorplanAndSketchShareTheWorld) {
    const auto f = sam::synth::generate_map(MapType::floorplan, 11);
    const auto s = sam::synth::generate_map(MapType::sketch, 11);
    EXPECT_EQ(f.world.junctions.size(), s.world.junctions.size());
    EXPECT_EQ(f.world.corridors.size(), s.world.corridors.size());
}

TEST(Render, SketchIsWarpedFloorplanIsNot) {
    const auto f = sam::synth::generate_map(MapType::floorplan, 2);
    const auto s = sam::synth::generate_map(MapType::sketch, 2);
    EXPECT_FALSE(f.rendering.transform.warped());
    EXPECT_TRUE(f.rendering.gt.sam.props().geotransform.has_value());
    EXPECT_FALSE(s.rendering.gt.sam.props().geotransform.has_value());
    // Pixel -> world through the floor-plan's geotransform lands on the node's world position
    // (GDAL's geotransform maps pixel corners, node x/y are pixel centres: docs/osm.md).
    const auto& g = *f.rendering.gt.sam.props().geotransform;
    for (auto v : f.rendering.gt.sam.nodes()) {
        const auto& n = f.rendering.gt.sam.node(v);
        const double u = n.x + 0.5, w = n.y + 0.5;
        EXPECT_NEAR(g[0] + g[1] * u + g[2] * w, *n.geo_x, 1e-6);
        EXPECT_NEAR(g[3] + g[4] * u + g[5] * w, *n.geo_y, 1e-6);
    }
}

TEST(Render, WrongWorldKindIsAnError) {
    const auto indoor = sam::synth::generate_indoor(1);
    EXPECT_THROW(sam::synth::render_satellite(indoor, 1), sam::Error);
    const auto outdoor = sam::synth::generate_outdoor(1);
    EXPECT_THROW(sam::synth::render_sketch(outdoor, 1), sam::Error);
}

}  // namespace
