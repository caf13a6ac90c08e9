// Floor-plan drawing styles beyond the classic mix (issue 15): occupancy grids, grey walls with
// textured floors, light thin-line CAD.
#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sam/error.hpp"
#include "sam/io/graphml.hpp"
#include "sam/synth/dataset.hpp"

namespace {

using sam::synth::FloorplanStyle;
using sam::synth::MapType;

sam::synth::GeneratedMap make(std::uint64_t seed, std::vector<FloorplanStyle> styles) {
    sam::synth::RenderOptions o;
    o.floorplan_styles = std::move(styles);
    return sam::synth::generate_map(MapType::floorplan, seed, o);
}

cv::Mat grey_of(const cv::Mat& bgr) {
    cv::Mat g;
    cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
    return g;
}

std::vector<unsigned char> png(const cv::Mat& m) {
    std::vector<unsigned char> buf;
    cv::imencode(".png", m, buf);
    return buf;
}

TEST(FloorplanStyles, ParseNamesListsAndGroups) {
    using sam::synth::parse_floorplan_styles;
    EXPECT_EQ(parse_floorplan_styles("thin"), std::vector<FloorplanStyle>{FloorplanStyle::thin});
    EXPECT_EQ(parse_floorplan_styles("thin,occupancy,thin"),
              (std::vector<FloorplanStyle>{FloorplanStyle::occupancy, FloorplanStyle::thin}));
    EXPECT_EQ(parse_floorplan_styles("classic"),
              (std::vector<FloorplanStyle>{FloorplanStyle::filled, FloorplanStyle::outlined, FloorplanStyle::colour}));
    EXPECT_EQ(parse_floorplan_styles("all").size(), 6u);
    EXPECT_EQ(parse_floorplan_styles("grey,all").size(), 6u);
    for (auto s : parse_floorplan_styles("all")) EXPECT_EQ(parse_floorplan_styles(sam::synth::to_string(s)).front(), s);
    try {
        parse_floorplan_styles("thin,paper");
        FAIL() << "no error for an unknown style";
    } catch (const sam::UsageError& e) {
        EXPECT_NE(std::string(e.what()).find("'paper'"), std::string::npos) << e.what();
    }
    EXPECT_THROW(parse_floorplan_styles(""), sam::UsageError);
    EXPECT_THROW(parse_floorplan_styles("thin,"), sam::UsageError);
}

TEST(FloorplanStyles, DefaultIsTheClassicMixAndRecordsNoStyle) {
    for (std::uint64_t seed = 0; seed < 8; ++seed) {
        const auto m = sam::synth::generate_map(MapType::floorplan, seed);
        const std::string s = m.rendering.style;
        EXPECT_TRUE(s == "filled" || s == "outlined" || s == "colour") << "seed " << seed << ": " << s;
        EXPECT_EQ(m.rendering.gt.sam.props().provenance.parameters.find("\"style\""), std::string::npos);
    }
    const auto m = make(3, {FloorplanStyle::grey});
    EXPECT_NE(m.rendering.gt.sam.props().provenance.parameters.find("\"style\":\"grey\""), std::string::npos);
}

TEST(FloorplanStyles, EveryStyleIsDrawnAndKeepsTheGroundTruth) {
    for (auto style : sam::synth::parse_floorplan_styles("all")) {
        int nodes = 0, dark = 0;
        for (std::uint64_t seed = 0; seed < 4; ++seed) {
            const auto m = make(seed, {style});
            const auto& r = m.rendering;
            EXPECT_EQ(r.style, sam::synth::to_string(style));
            // The world and its SAM do not depend on the style.
            const auto classic = sam::synth::generate_map(MapType::floorplan, seed);
            EXPECT_EQ(r.gt.sam.num_nodes(), classic.rendering.gt.sam.num_nodes()) << r.style << " seed " << seed;
            const cv::Mat g = grey_of(r.image);
            for (auto v : r.gt.sam.nodes()) {
                const auto& n = r.gt.sam.node(v);
                const int x = static_cast<int>(n.x), y = static_cast<int>(n.y);
                ++nodes;
                if (g.at<unsigned char>(y, x) < 128) ++dark;
            }
        }
        // Nodes sit on free space as drawn (a label, door arc or speck of clutter may touch a few).
        EXPECT_LT(dark * 20, nodes) << sam::synth::to_string(style) << ": " << dark << " of " << nodes << " nodes on ink";
    }
}

TEST(FloorplanStyles, SameSeedSameBytes) {
    for (auto style : sam::synth::parse_floorplan_styles("occupancy,grey,thin")) {
        const auto a = make(5, {style}), b = make(5, {style});
        EXPECT_EQ(png(a.rendering.image), png(b.rendering.image)) << sam::synth::to_string(style);
        EXPECT_EQ(sam::io::to_graphml(a.rendering.gt.sam), sam::io::to_graphml(b.rendering.gt.sam));
    }
    // A list draws one of its styles per map, the same one for the same seed.
    const auto all = sam::synth::parse_floorplan_styles("all");
    sam::synth::RenderOptions o;
    o.floorplan_styles = all;
    o.long_side = 300;
    std::vector<std::string> seen;
    for (std::uint64_t seed = 0; seed < 30; ++seed) {
        const auto m = sam::synth::generate_map(MapType::floorplan, seed, o);
        if (seed < 3) {
            EXPECT_EQ(m.rendering.style, sam::synth::generate_map(MapType::floorplan, seed, o).rendering.style);
        }
        seen.push_back(m.rendering.style);
    }
    std::sort(seen.begin(), seen.end());
    EXPECT_EQ(std::unique(seen.begin(), seen.end()) - seen.begin(), 6) << "30 maps should show every style";
}

TEST(FloorplanStyles, OccupancyGridHasFreeOccupiedAndUnknown) {
    for (std::uint64_t seed = 0; seed < 5; ++seed) {
        const auto m = make(seed, {FloorplanStyle::occupancy});
        const cv::Mat g = grey_of(m.rendering.image);
        const cv::Mat& free = m.rendering.free_mask;
        cv::Mat near_free, inner;
        cv::dilate(free, near_free, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(9, 9)));
        cv::erode(free, inner, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7)));
        // Three levels: the unknown grey is the commonest value away from the building.
        std::vector<int> hist(256, 0);
        for (int y = 0; y < g.rows; ++y)
            for (int x = 0; x < g.cols; ++x)
                if (!near_free.at<unsigned char>(y, x)) ++hist[g.at<unsigned char>(y, x)];
        const int unknown = static_cast<int>(std::max_element(hist.begin(), hist.end()) - hist.begin());
        EXPECT_GE(unknown, 100);
        EXPECT_LE(unknown, 220);
        int bright_outside = 0, inner_n = 0, inner_bright = 0, wall_n = 0;
        for (int y = 0; y < g.rows; ++y)
            for (int x = 0; x < g.cols; ++x) {
                const int v = g.at<unsigned char>(y, x);
                if (!near_free.at<unsigned char>(y, x) && v > unknown) ++bright_outside;
                if (inner.at<unsigned char>(y, x)) {
                    ++inner_n;
                    if (v > unknown) ++inner_bright;
                }
                if (near_free.at<unsigned char>(y, x) && !free.at<unsigned char>(y, x) && v < 60) ++wall_n;
            }
        EXPECT_EQ(bright_outside, 0) << "seed " << seed << ": free cells away from the free space";
        EXPECT_GT(inner_bright, inner_n * 95 / 100) << "seed " << seed;
        EXPECT_GT(wall_n, 200) << "seed " << seed << ": no occupied cells along the walls";
    }
}

TEST(FloorplanStyles, ThinLinesAreLight) {
    for (std::uint64_t seed = 0; seed < 5; ++seed) {
        const auto m = make(seed, {FloorplanStyle::thin});
        double lo = 0, hi = 0;
        cv::minMaxLoc(grey_of(m.rendering.image), &lo, &hi);
        EXPECT_GE(lo, 100) << "seed " << seed << ": a stroke darker than the thin style's light inks";
        EXPECT_GE(hi, 240);
    }
}

TEST(FloorplanStyles, GreyWallsAreGrey) {
    for (std::uint64_t seed = 0; seed < 5; ++seed) {
        const auto m = make(seed, {FloorplanStyle::grey});
        const cv::Mat g = grey_of(m.rendering.image);
        // The wall band: just outside the free space.
        cv::Mat band;
        cv::dilate(m.rendering.free_mask, band, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
        band &= ~m.rendering.free_mask;
        // Filled in mid grey (a thick wall is outlined in the ink colour, a pixel either side).
        int n = 0, grey = 0;
        for (int y = 0; y < g.rows; ++y)
            for (int x = 0; x < g.cols; ++x)
                if (band.at<unsigned char>(y, x)) {
                    ++n;
                    const int v = g.at<unsigned char>(y, x);
                    if (v >= 85 && v <= 175) ++grey;
                }
        EXPECT_GT(grey * 10, n * 3) << "seed " << seed << ": " << grey << " of " << n << " wall pixels grey";
    }
}

}  // namespace
