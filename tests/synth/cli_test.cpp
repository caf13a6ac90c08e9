// sam-synth command line: exit codes, stdout manifest, bad arguments.
#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "sam_test_paths.hpp"

namespace fs = std::filesystem;

namespace {

struct Result {
    int rc = -1;
    std::string out;
};

Result run(const std::string& args) {
    const std::string cmd = std::string(sam::test::tools_dir) + "/sam-synth/sam-synth " + args + " 2>/dev/null";
    Result r;
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return r;
    std::array<char, 4096> buf{};
    while (std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
    const int status = ::pclose(p);
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

std::string tmp(const std::string& name) {
    const fs::path p = fs::path(sam::test::binary_dir) / "tests" / "synth_tmp" / ("cli_" + name);
    fs::remove_all(p);
    return p.string();
}

TEST(SamSynthCli, Help) { EXPECT_EQ(run("--help").rc, 0); }

TEST(SamSynthCli, WritesAndPrintsManifest) {
    const auto dir = tmp("ok");
    const auto r = run("--type floorplan --seed 7 --count 2 --out " + dir);
    EXPECT_EQ(r.rc, 0);
    EXPECT_EQ(r.out.rfind("image,graphml,geometry,mask,seed,type", 0), 0u);
    EXPECT_NE(r.out.find("floorplan_000008.png"), std::string::npos);
    EXPECT_TRUE(fs::exists(fs::path(dir) / "floorplan_000007.graphml"));
    // Existing output without --overwrite: runtime error, nothing replaced.
    EXPECT_EQ(run("--type floorplan --seed 7 --count 2 --out " + dir).rc, 1);
    EXPECT_EQ(run("--type floorplan --seed 7 --count 2 --overwrite --out " + dir).rc, 0);
}

TEST(SamSynthCli, UsageErrors) {
    const auto dir = tmp("usage");
    EXPECT_EQ(run("").rc, 2);
    EXPECT_EQ(run("--type photo --seed 1 --out " + dir).rc, 2);
    EXPECT_EQ(run("--type sketch --out " + dir).rc, 2);              // no seed
    EXPECT_EQ(run("--type sketch --seed 1").rc, 2);                   // no out
    EXPECT_EQ(run("--type sketch --seed x --out " + dir).rc, 2);
    EXPECT_EQ(run("--type sketch --seed 1 --count 0 --out " + dir).rc, 2);
    EXPECT_EQ(run("--type sketch --seed 1 --size 5 --out " + dir).rc, 2);
    EXPECT_EQ(run("--type sketch --seed 1 --bogus --out " + dir).rc, 2);
}

TEST(SamSynthCli, UnwritableOutputIsARuntimeError) {
    const auto dir = tmp("file");
    fs::create_directories(fs::path(dir).parent_path());
    { FILE* f = std::fopen(dir.c_str(), "w"); ASSERT_TRUE(f); std::fclose(f); }
    EXPECT_EQ(run("--type sketch --seed 1 --out " + dir).rc, 1);
}

}  // namespace
