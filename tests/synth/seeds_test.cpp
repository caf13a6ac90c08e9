// The generator never fails on a seed (issue 16, defect 2): every seed of the first hundred of
// each documented split (datasets/README.md: train 0.., validation 100000.., test 200000..)
// makes a valid map of every type at sizes across the supported range 200..8000 px.
// SAM_SYNTH_SEEDS=N checks N seeds per split instead of 100 (a longer sweep by hand).
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "sam/graph/validate.hpp"
#include "sam/io/graphml.hpp"
#include "sam/synth/dataset.hpp"

namespace {

using sam::synth::MapType;

constexpr std::uint64_t kSplits[] = {0, 100000, 200000};
// The minimum, the default and the maximum, and sizes between (odd ones included).
constexpr int kSizes[] = {200, 201, 250, 333, 500, 640, 999, 1000, 1001, 1500, 2000, 3000, 4500, 6000, 8000};
constexpr MapType kTypes[] = {MapType::floorplan, MapType::sketch, MapType::satellite};

int seeds_per_split() {
    const char* v = std::getenv("SAM_SYNTH_SEEDS");
    return v && std::atoi(v) > 0 ? std::atoi(v) : 100;
}

std::string where(MapType type, std::uint64_t seed, int size) {
    return std::string(sam::synth::to_string(type)) + " seed " + std::to_string(seed) + " --size " + std::to_string(size);
}

// What is wrong with a rendering's SAM (empty when nothing): it validates, has nodes, and
// every node lies inside the image (the validator's rule).
std::string problems(const sam::synth::Rendering& r) {
    const auto& sam = r.gt.sam;
    const auto report = sam::validate(sam);
    if (!report.valid()) return report.to_text();
    if (sam.num_nodes() == 0) return "no nodes";
    if (sam.props().image_width <= 0 || sam.props().image_height <= 0) return "no image size";
    for (auto v : sam.nodes())
        if (!sam::inside_image(sam.props(), sam.node(v).x, sam.node(v).y)) return "node " + sam.node(v).id + " outside the image";
    return {};
}

// Collects failures and reports them in one assertion (a sweep of thousands of maps).
struct Failures {
    std::vector<std::string> list;
    void add(const std::string& what, const std::string& why) {
        if (!why.empty()) list.push_back(what + ": " + why);
    }
    std::string text() const {
        std::string out;
        for (std::size_t i = 0; i < list.size() && i < 20; ++i) out += list[i] + "\n";
        return out;
    }
};

// The layouts (the SAM of the full rendering, without painting) of every seed at every size.
TEST(SynthSeeds, EverySeedLaysOutAtEverySize) {
    sam::synth::RenderOptions o;
    o.layout_only = true;
    Failures failures;
    int maps = 0;
    for (std::uint64_t first : kSplits) {
        for (int i = 0; i < seeds_per_split(); ++i) {
            const std::uint64_t seed = first + static_cast<std::uint64_t>(i);
            const sam::synth::World indoor = sam::synth::generate_indoor(seed);
            const sam::synth::World outdoor = sam::synth::generate_outdoor(seed);
            for (MapType type : kTypes) {
                for (int size : kSizes) {
                    o.long_side = size;
                    ++maps;
                    try {
                        const auto r = sam::synth::render(type, type == MapType::satellite ? outdoor : indoor, seed, o);
                        failures.add(where(type, seed, size), problems(r));
                    } catch (const std::exception& e) {
                        failures.add(where(type, seed, size), e.what());
                    }
                }
            }
        }
    }
    EXPECT_TRUE(failures.list.empty()) << failures.list.size() << " of " << maps << " layouts failed:\n" << failures.text();
}

// Whole maps, painted: every seed at the minimum size, the first 20 of each split at the
// default, one per type at the maximum. The image has the SAM's size, and the SAM is the one
// the layout alone gives.
TEST(SynthSeeds, WholeMapsAtTheMinimumDefaultAndMaximumSize) {
    Failures failures;
    auto check = [&](MapType type, std::uint64_t seed, int size) {
        sam::synth::RenderOptions o;
        o.long_side = size;
        try {
            const auto m = sam::synth::generate_map(type, seed, o);
            const auto& r = m.rendering;
            std::string why = problems(r);
            if (why.empty() && (r.image.cols != r.gt.sam.props().image_width || r.image.rows != r.gt.sam.props().image_height))
                why = "image size differs from the SAM's";
            if (why.empty() && r.image.size() != r.free_mask.size()) why = "mask size differs from the image's";
            if (why.empty()) {
                o.layout_only = true;
                const auto l = sam::synth::generate_map(type, seed, o);
                if (sam::io::to_graphml(l.rendering.gt.sam) != sam::io::to_graphml(r.gt.sam)) why = "layout_only gives another SAM";
            }
            failures.add(where(type, seed, size), why);
        } catch (const std::exception& e) {
            failures.add(where(type, seed, size), e.what());
        }
    };
    for (std::uint64_t first : kSplits)
        for (int i = 0; i < seeds_per_split(); ++i)
            for (MapType type : kTypes) {
                const std::uint64_t seed = first + static_cast<std::uint64_t>(i);
                check(type, seed, 200);
                if (i < 20) check(type, seed, 1000);
            }
    for (MapType type : kTypes) check(type, 0, 8000);
    EXPECT_TRUE(failures.list.empty()) << failures.list.size() << " maps failed:\n" << failures.text();
}

// The seeds issue 16 named (they failed at the default size before). A sketch that can only
// keep its node spacing without some doors leaves them out, says so in the provenance, and
// does so the same way every time.
TEST(SynthSeeds, SeedsThatFailedBefore) {
    for (std::uint64_t seed : {529u, 586u, 878u, 1677u, 200038u}) {
        const auto a = sam::synth::generate_map(MapType::sketch, seed);
        EXPECT_EQ(problems(a.rendering), "") << "sketch " << seed;
        EXPECT_GT(a.rendering.retry.closed_rooms, 0) << "sketch " << seed;
        EXPECT_NE(a.rendering.gt.sam.props().provenance.parameters.find("\"layout_retry\":{\"rounds\":1"), std::string::npos)
            << a.rendering.gt.sam.props().provenance.parameters;
        const auto b = sam::synth::generate_map(MapType::sketch, seed);
        EXPECT_EQ(sam::io::to_graphml(a.rendering.gt.sam), sam::io::to_graphml(b.rendering.gt.sam));
        std::vector<unsigned char> pa, pb;
        cv::imencode(".png", a.rendering.image, pa);
        cv::imencode(".png", b.rendering.image, pb);
        EXPECT_EQ(pa, pb) << "sketch " << seed;
    }
    // A road end at the map's border, half a pixel from the edge: moved along its road.
    for (std::uint64_t seed : {179u, 200097u}) {
        const auto m = sam::synth::generate_map(MapType::satellite, seed);
        EXPECT_EQ(problems(m.rendering), "") << "satellite " << seed;
    }
    // A map laid out at the first try records nothing.
    EXPECT_EQ(sam::synth::generate_map(MapType::sketch, 0).rendering.gt.sam.props().provenance.parameters.find("layout_retry"),
              std::string::npos);
}

}  // namespace
