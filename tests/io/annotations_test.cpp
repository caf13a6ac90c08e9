// The project's own annotations (annotations/): every file is listed in the manifest, reads,
// validates without errors and warnings, and records its map's size; where the map image is
// found (../shared/data, never copied into the repository) the sizes agree.
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "sam/graph/validate.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"
#include "sam_test_paths.hpp"

namespace sam {
namespace {

namespace fs = std::filesystem;

struct Entry {
    std::string annotation, image;
};

std::vector<Entry> manifest() {
    std::ifstream in(fs::path(test::source_dir) / "annotations" / "manifest.csv");
    std::vector<Entry> out;
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        const auto comma = line.find(',');
        out.push_back({line.substr(0, comma), comma == std::string::npos ? "" : line.substr(comma + 1)});
    }
    return out;
}

TEST(Annotations, EveryFileIsInTheManifest) {
    std::set<std::string> listed;
    for (const auto& e : manifest()) listed.insert(e.annotation);
    ASSERT_FALSE(listed.empty());
    for (const auto& f : fs::directory_iterator(fs::path(test::source_dir) / "annotations")) {
        if (f.path().extension() != ".graphml") continue;
        EXPECT_TRUE(listed.count(f.path().filename().string())) << f.path() << " is not in annotations/manifest.csv";
    }
}

TEST(Annotations, ReadValidateAndMatchTheirMaps) {
    int checked_images = 0;
    for (const auto& e : manifest()) {
        SCOPED_TRACE(e.annotation);
        const Sam sam = io::read_graphml((fs::path(test::source_dir) / "annotations" / e.annotation).string());
        const auto report = validate(sam);
        EXPECT_EQ(report.errors(), 0u);
        EXPECT_EQ(report.warnings(), 0u);
        EXPECT_EQ(sam.props().image, fs::path(e.image).filename().string());
        ASSERT_GT(sam.props().image_width, 0);
        const fs::path image = fs::path(test::shared_dir) / e.image;
        if (!fs::exists(image)) continue;  // the shared data is optional; the rest is checked
        const auto size = io::image_size(image.string());
        EXPECT_EQ(size.width, sam.props().image_width);
        EXPECT_EQ(size.height, sam.props().image_height);
        ++checked_images;
    }
    if (checked_images == 0) GTEST_SKIP() << "map images not found under " << test::shared_dir << " (sizes not checked)";
}

}  // namespace
}  // namespace sam
