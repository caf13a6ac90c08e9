#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "sam/error.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"
#include "sam/nodes/predict.hpp"
#include "sam/train/augment.hpp"
#include "sam/train/sampler.hpp"
#include "synthetic_maps.hpp"

using namespace sam::train;

namespace {
double nearest(const std::vector<cv::Point2d>& pts, cv::Point2d p) {
    double best = 1e300;
    for (const auto& q : pts) best = std::min(best, std::hypot(p.x - q.x, p.y - q.y));
    return best;
}

void check_radii(double radius) {
    std::vector<TrainingMap> maps{sam::test::corridor_map(1), sam::test::corridor_map(2)};
    SamplerOptions o;
    o.positive_radius = radius;
    auto samples = sample_points(maps, o, 42);
    std::size_t cps = maps[0].changepoints.size() + maps[1].changepoints.size();
    int pos = 0, neg = 0, hard = 0;
    double farthest = 0;
    for (const auto& s : samples) {
        const double d = nearest(maps[static_cast<std::size_t>(s.map)].changepoints, s.point);
        if (s.label == 1) {
            ++pos;
            EXPECT_LE(d, radius + 1e-9);
            farthest = std::max(farthest, d);
        } else {
            ++neg;
            EXPECT_GE(d, o.margin());
            if (d < o.margin() + o.hard_width) ++hard;
        }
        EXPECT_GE(s.point.x, 0);
        EXPECT_LE(s.point.x, maps[static_cast<std::size_t>(s.map)].image.cols - 1);
    }
    EXPECT_EQ(pos, static_cast<int>(60 * cps));
    EXPECT_NEAR(neg, 1.2 * 60 * cps, 2);
    EXPECT_GT(farthest, 0.8 * radius);          // the whole disc is used
    EXPECT_GT(hard, static_cast<int>(0.3 * neg));  // hard negatives near junctions
}
}  // namespace

TEST(Sampler, SketchRadius15) { check_radii(15); }
TEST(Sampler, SatelliteRadius2_5) { check_radii(2.5); }

TEST(Sampler, RouteNegativesLieOnTheRoutesAwayFromChangepoints) {
    auto m = sam::test::corridor_map(4);
    const int y = static_cast<int>(m.changepoints.front().y);
    m.routes = {{{15.0, double(y)}, {m.image.cols - 15.0, double(y)}}};  // the main corridor
    SamplerOptions o;
    o.positive_radius = 10;
    o.hard_fraction = 0;
    o.structure_fraction = 0;
    o.route_fraction = 1.0;
    const auto samples = sample_points({m}, o, 3);
    int neg = 0;
    for (const auto& s : samples) {
        if (s.label == 1) continue;
        ++neg;
        EXPECT_LE(std::abs(s.point.y - y), o.route_jitter + 1e-9);
        EXPECT_GE(s.point.x, 15.0 - o.route_jitter - 1e-9);
        EXPECT_GE(nearest(m.changepoints, s.point), o.margin());
    }
    EXPECT_NEAR(neg, 1.2 * 60 * m.changepoints.size(), 2);
    // Maps without routes (reference JSON with no edges) fall back to the other kinds.
    m.routes.clear();
    EXPECT_EQ(sample_points({m}, o, 3).size(), samples.size());
}

TEST(Sampler, DeterministicForASeed) {
    std::vector<TrainingMap> maps{sam::test::corridor_map(3)};
    auto a = sample_points(maps, {}, 7), b = sample_points(maps, {}, 7), c = sample_points(maps, {}, 8);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].point, b[i].point);
    EXPECT_NE(a[0].point, c[0].point);
}

TEST(Augment, PlainPatchIsTheCropAndZeroOutside) {
    cv::Mat img(40, 50, CV_8UC3, cv::Scalar(10, 20, 30));
    img.at<cv::Vec3b>(20, 25) = {200, 100, 50};
    auto map = sam::nodes::scale_map(img, 1.0);
    std::mt19937_64 rng(1);
    cv::Mat p = extract_patch(map, {25, 20}, 11, {}, rng, false);
    EXPECT_EQ(p.at<cv::Vec3b>(5, 5), (cv::Vec3b{200, 100, 50}));
    cv::Mat corner = extract_patch(map, {0, 0}, 11, {}, rng, false);
    EXPECT_EQ(corner.at<cv::Vec3b>(0, 0), (cv::Vec3b{0, 0, 0}));
    EXPECT_EQ(corner.at<cv::Vec3b>(5, 5), (cv::Vec3b{10, 20, 30}));
    // Augmented patches keep the size and vary with the random state.
    cv::Mat a = extract_patch(map, {25, 20}, 11, {}, rng, true), b = extract_patch(map, {25, 20}, 11, {}, rng, true);
    EXPECT_EQ(a.size(), cv::Size(11, 11));
    EXPECT_GT(cv::norm(a, b, cv::NORM_L1), 0.0);
}

TEST(Dataset, CsvManifestOfImageAndGraphml) {
    namespace fs = std::filesystem;
    const fs::path dir = fs::temp_directory_path() / "sam_train_manifest_test";
    fs::create_directories(dir);
    auto m = sam::test::corridor_map(4);
    sam::io::write_image(m.image, (dir / "a.png").string(), true);
    sam::Sam s;
    for (auto& c : m.changepoints) s.add_node(sam::NodeKind::changepoint, c.x, c.y);
    s.add_node(sam::NodeKind::destination, 20, 20);
    sam::io::write_graphml(s, (dir / "a.graphml").string(), true);
    std::ofstream(dir / "list.csv") << "image,graphml\na.png,a.graphml\n";
    auto maps = load_maps((dir / "list.csv").string());
    ASSERT_EQ(maps.size(), 1u);
    EXPECT_EQ(maps[0].changepoints.size(), m.changepoints.size());
    EXPECT_EQ(maps[0].destinations.size(), 1u);
    std::ofstream(dir / "list.json") << R"({"maps": [{"image": "a.png", "graph": "a.graphml"}]})";
    EXPECT_EQ(load_maps((dir / "list.json").string()).size(), 1u);
    EXPECT_EQ(load_maps(dir.string()).size(), 1u);
    std::ofstream(dir / "bad.csv") << "a.png\n";
    EXPECT_THROW(load_maps((dir / "bad.csv").string()), sam::FormatError);
    EXPECT_THROW(select_maps(maps, {"nope"}, true), sam::UsageError);
    fs::remove_all(dir);
}
