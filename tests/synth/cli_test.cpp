// sam-synth command line: exit codes, stdout manifest, bad arguments, reruns of an
// unfinished run, interrupts.
#include <array>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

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
    EXPECT_EQ(run("--type sketch --seed 1 --styles thin --out " + dir).rc, 2);     // floor-plans only
    EXPECT_EQ(run("--type floorplan --seed 1 --styles paper --out " + dir).rc, 2);  // no such style
    EXPECT_EQ(run("--type sketch --seed 1 --bogus --out " + dir).rc, 2);
}

std::string bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// Every file of a folder by name, with its bytes.
std::map<std::string, std::string> folder(const std::string& dir) {
    std::map<std::string, std::string> out;
    for (const auto& f : fs::directory_iterator(dir)) out[f.path().filename().string()] = bytes(f.path());
    return out;
}

std::size_t temporary_files(const std::string& dir) {
    std::size_t n = 0;
    for (const auto& f : fs::directory_iterator(dir))
        if (f.path().filename().string().find(".tmp") != std::string::npos) ++n;
    return n;
}

// Starts sam-synth with args (stdout and stderr to /dev/null); returns its pid.
pid_t start(const std::vector<std::string>& args) {
    const std::string bin = std::string(sam::test::tools_dir) + "/sam-synth/sam-synth";
    const pid_t pid = ::fork();
    if (pid == 0) {
        const int null = ::open("/dev/null", O_WRONLY);
        ::dup2(null, 1);
        ::dup2(null, 2);
        std::vector<char*> argv{const_cast<char*>(bin.c_str())};
        for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        ::execv(bin.c_str(), argv.data());
        ::_exit(127);
    }
    return pid;
}

// Waits (polling, at most about 120 s) until done() holds; false if it never did.
template <typename Done>
bool wait_for(Done done) {
    for (int i = 0; i < 12000; ++i) {
        if (done()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
}

bool has_png(const std::string& dir) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return false;
    for (const auto& f : fs::directory_iterator(dir, ec))
        if (f.path().extension() == ".png") return true;
    return false;
}

// A folder without manifest.csv is an unfinished run (the manifest is written last): a
// rerun without --overwrite completes it, with the same bytes as an uninterrupted run.
TEST(SamSynthCli, RerunCompletesAnUnfinishedRun) {
    const auto dir = tmp("unfinished");
    ASSERT_EQ(run("--type sketch --seed 3 --count 3 --out " + dir).rc, 0);
    const auto complete = folder(dir);
    ASSERT_EQ(complete.size(), 16u);  // 3 maps x (png, graphml, 3 GeoJSON layers) + manifest
    // What an interrupted run leaves: some maps, no manifest.
    fs::remove(fs::path(dir) / "manifest.csv");
    fs::remove(fs::path(dir) / "sketch_000005.png");
    fs::remove(fs::path(dir) / "sketch_000005.graphml");
    EXPECT_EQ(run("--type sketch --seed 3 --count 3 --out " + dir).rc, 0);
    EXPECT_EQ(folder(dir), complete);
    // A complete dataset is replaced only with --overwrite.
    EXPECT_EQ(run("--type sketch --seed 3 --count 3 --out " + dir).rc, 1);
    EXPECT_EQ(run("--type sketch --seed 3 --count 3 --overwrite --out " + dir).rc, 0);
    EXPECT_EQ(folder(dir), complete);
}

// SIGINT or SIGTERM in the middle of a run: no temporary file and no manifest are left, and
// a rerun without --overwrite then completes the dataset.
TEST(SamSynthCli, InterruptLeavesNoTemporaryFilesAndARerunWorks) {
    for (int sig : {SIGINT, SIGTERM}) {
        const auto dir = tmp("interrupt_" + std::to_string(sig));
        const pid_t pid = start({"--type", "sketch", "--seed", "0", "--count", "400", "--masks", "--out", dir});
        ASSERT_GT(pid, 0);
        const bool started = wait_for([&] { return has_png(dir); });
        ::kill(pid, sig);
        int status = 0;
        ASSERT_EQ(::waitpid(pid, &status, 0), pid);
        ASSERT_TRUE(started) << "sam-synth wrote no map";
        EXPECT_TRUE((WIFSIGNALED(status) && WTERMSIG(status) == sig) || (WIFEXITED(status) && WEXITSTATUS(status) == 128 + sig))
            << "status " << status;
        EXPECT_EQ(temporary_files(dir), 0u) << "signal " << sig;
        EXPECT_FALSE(fs::exists(fs::path(dir) / "manifest.csv"));
        EXPECT_EQ(run("--type sketch --seed 0 --count 2 --masks --out " + dir).rc, 0);
        EXPECT_TRUE(fs::exists(fs::path(dir) / "manifest.csv"));
    }
}

// Replacing a complete dataset removes its manifest first: interrupted, the folder is marked
// unfinished instead of an old manifest describing a mix of old and new maps.
TEST(SamSynthCli, InterruptedOverwriteLeavesNoOldManifest) {
    const auto dir = tmp("overwrite");
    ASSERT_EQ(run("--type sketch --seed 0 --count 1 --out " + dir).rc, 0);
    const pid_t pid = start({"--type", "sketch", "--seed", "0", "--count", "400", "--overwrite", "--out", dir});
    ASSERT_GT(pid, 0);
    const bool removed = wait_for([&] { return !fs::exists(fs::path(dir) / "manifest.csv"); });
    ::kill(pid, SIGTERM);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(removed);
    EXPECT_FALSE(fs::exists(fs::path(dir) / "manifest.csv"));
    EXPECT_EQ(temporary_files(dir), 0u);
}

TEST(SamSynthCli, UnwritableOutputIsARuntimeError) {
    const auto dir = tmp("file");
    fs::create_directories(fs::path(dir).parent_path());
    { FILE* f = std::fopen(dir.c_str(), "w"); ASSERT_TRUE(f); std::fclose(f); }
    EXPECT_EQ(run("--type sketch --seed 1 --out " + dir).rc, 1);
}

}  // namespace
