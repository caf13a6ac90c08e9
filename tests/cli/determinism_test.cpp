// Determinism of the tools without LibTorch (issue 16): sam-synth gives the same bytes for the
// same seed in every output it writes, and sam-nav sim the same report and pictures, whatever
// the thread environment (OMP_NUM_THREADS, OPENBLAS_NUM_THREADS) says.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "../io/test_util.hpp"
#include "determinism.hpp"
#include "tool_runner.hpp"

namespace sam {
namespace {

namespace fs = std::filesystem;
using test::run_tool;
using test::same_folders;
using test::ScopedEnv;

// Runs sam-synth twice into two folders (the second with one OpenMP / BLAS thread) and compares
// everything it wrote: images, GraphML, GeoJSON, masks, GeoTIFF, OSM and the manifest.
void synth_twice(const std::string& type, const std::string& extra) {
    const auto dir = test::scratch_dir("determinism_synth_" + type);
    const std::string args = "--type " + type + " --seed 200000 " + extra + " --out ";
    const auto a = run_tool("sam-synth", args + (dir / "a").string(), {}, "det_synth");
    ASSERT_EQ(a.rc, 0) << a.err;
    test::ToolResult b;
    {
        ScopedEnv omp("OMP_NUM_THREADS", "1"), blas("OPENBLAS_NUM_THREADS", "1");
        b = run_tool("sam-synth", args + (dir / "b").string(), {}, "det_synth");
    }
    ASSERT_EQ(b.rc, 0) << b.err;
    EXPECT_EQ(a.out, b.out);  // the manifest on stdout
    EXPECT_TRUE(same_folders(dir / "a", dir / "b"));
    fs::remove_all(dir);
}

TEST(SynthDeterminism, SketchSameSeedSameBytes) {
    synth_twice("sketch", "--count 2 --masks");
}

TEST(SynthDeterminism, FloorplanSameSeedSameBytes) {
    synth_twice("floorplan", "--count 2 --masks");
}

TEST(SynthDeterminism, SatelliteWithGeorefSameSeedSameBytes) {
    synth_twice("satellite", "--count 1 --masks --georef");
    // The folder holds every kind of output: check that the comparison covered them.
    const auto dir = test::scratch_dir("determinism_synth_satellite_kinds");
    ASSERT_EQ(run_tool("sam-synth", "--type satellite --seed 200000 --masks --georef --out " + dir.string()).rc, 0);
    for (const char* f : {"satellite_200000.png", "satellite_200000.graphml", "satellite_200000.points.geojson",
                          "satellite_200000.lines.geojson", "satellite_200000.polygons.geojson",
                          "satellite_200000_mask.png", "satellite_200000.tif", "satellite_200000.osm", "manifest.csv"})
        EXPECT_TRUE(fs::exists(dir / f)) << f;
    fs::remove_all(dir);
}

// sam-nav sim with the GLN localiser (the exported network, own arithmetic) and pictures:
// the JSON report and every picture are the same on a second run and under other thread
// settings.
TEST(SimDeterminism, SameSeedSameReportAndPictures) {
    const auto dir = test::scratch_dir("determinism_sim");
    const std::string args = "sim --seed 200000 --episodes 3 --difficulty easy --localiser sls-aug --json --pictures ";
    const auto a = run_tool("sam-nav", args + (dir / "a").string(), {}, "det_sim");
    ASSERT_EQ(a.rc, 0) << a.err;
    ASSERT_NE(a.out.find("\"sr_nav\""), std::string::npos) << a.out;
    const auto b = run_tool("sam-nav", args + (dir / "b").string(), {}, "det_sim");
    test::ToolResult c;
    {
        ScopedEnv omp("OMP_NUM_THREADS", "3"), blas("OPENBLAS_NUM_THREADS", "1");
        c = run_tool("sam-nav", args + (dir / "c").string(), {}, "det_sim");
    }
    ASSERT_EQ(b.rc, 0) << b.err;
    ASSERT_EQ(c.rc, 0) << c.err;
    EXPECT_EQ(a.out, b.out);
    EXPECT_EQ(a.out, c.out);
    EXPECT_TRUE(same_folders(dir / "a", dir / "b"));
    EXPECT_TRUE(same_folders(dir / "a", dir / "c"));
    fs::remove_all(dir);
}

// The oracle localiser has no network: the same seed drives the same episodes.
TEST(SimDeterminism, OracleSameSeedSameReport) {
    const std::string args = "sim --seed 200010 --episodes 4 --difficulty medium --localiser oracle --json";
    const auto a = run_tool("sam-nav", args, {}, "det_sim_oracle");
    const auto b = run_tool("sam-nav", args, {}, "det_sim_oracle");
    ASSERT_EQ(a.rc, 0) << a.err;
    ASSERT_EQ(b.rc, 0) << b.err;
    EXPECT_EQ(a.out, b.out);
}

}  // namespace
}  // namespace sam
