// sam-read gives the same bytes (GraphML, --scores heat map, --draw picture) for the same map:
// on a second run, and whatever --threads, OMP_NUM_THREADS and OPENBLAS_NUM_THREADS say
// (issue 16, defect 9: the score digits used to change with them). The maps are small
// generated ones (sam-synth), so that every case stays well under 30 s on two cores.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "../io/test_util.hpp"
#include "determinism.hpp"
#include "sam/io/graphml.hpp"
#include "tool_runner.hpp"

namespace sam {
namespace {

namespace fs = std::filesystem;
using test::run_tool;
using test::same_folders;
using test::ScopedEnv;

struct Env {
    std::optional<std::string> omp, blas;
    std::string name() const {
        return "OMP_NUM_THREADS=" + omp.value_or("unset") + " OPENBLAS_NUM_THREADS=" + blas.value_or("unset");
    }
};

class SamReadDeterminism : public ::testing::Test {
protected:
    // One folder per process: ctest runs each case in a process of its own, side by side, and one
    // case's TearDownTestSuite must not remove the maps another is reading.
    static fs::path maps() {
        return fs::path(test::binary_dir) / "scratch" / ("determinism_read_maps_" + std::to_string(::getpid()));
    }
    static void SetUpTestSuite() {
        fs::remove_all(maps());
        for (const char* type : {"sketch", "floorplan"}) {
            const auto r = run_tool("sam-synth",
                                    std::string("--type ") + type + " --seed 200000 --out " + (maps() / type).string(),
                                    {}, "det_read_synth");
            ASSERT_EQ(r.rc, 0) << r.err;
        }
    }
    static void TearDownTestSuite() { fs::remove_all(maps()); }

    // Reads MAP with ARGS into OUT (sam.graphml, and the pictures ARGS names there) under ENV.
    static void read(const std::string& args, const fs::path& out, const Env& env) {
        fs::create_directories(out);
        ScopedEnv omp("OMP_NUM_THREADS", env.omp), blas("OPENBLAS_NUM_THREADS", env.blas);
        std::string a = args;
        for (std::size_t at; (at = a.find("@")) != std::string::npos;) a.replace(at, 1, out.string() + "/");
        const auto r = run_tool("sam-read", a + " -o " + (out / "sam.graphml").string(), {}, "det_read");
        ASSERT_EQ(r.rc, 0) << env.name() << ": " << r.err;
    }

    // Every run of `variants` (--threads value, environment) gives the bytes of the first.
    static void expect_same(const std::string& name, const std::string& args,
                            const std::vector<std::pair<int, Env>>& variants) {
        const auto dir = test::scratch_dir("determinism_read_" + name);
        for (std::size_t i = 0; i < variants.size(); ++i) {
            const auto& [threads, env] = variants[i];
            const auto out = dir / std::to_string(i);
            read(args + " --threads " + std::to_string(threads), out, env);
            if (i == 0) continue;
            EXPECT_TRUE(same_folders(dir / "0", out))
                << "--threads " << threads << " " << env.name() << " against --threads " << variants[0].first << " "
                << variants[0].second.name();
        }
        fs::remove_all(dir);
    }
};

const Env unset{};
Env omp(const char* n) {
    return {std::string(n), std::nullopt};
}

// A whole read with every output, twice, and the provenance records the threads the
// arithmetic ran with.
TEST_F(SamReadDeterminism, SameMapTwiceSameBytes) {
    const std::string args =
        "--type sketch " + (maps() / "sketch" / "sketch_200000.png").string() + " --scores @scores.png --draw @sam.png";
    expect_same("twice", args, {{2, unset}, {2, unset}});
    const auto dir = test::scratch_dir("determinism_read_provenance");
    read(args + " --threads 3", dir, unset);
    const Sam sam = io::read_graphml((dir / "sam.graphml").string());
    EXPECT_GT(sam.num_edges(), 10u);  // a read with edges: their scores are compared too
    const auto params = nlohmann::json::parse(sam.props().provenance.parameters);
    ASSERT_TRUE(params.contains("compute_threads")) << params.dump();
    EXPECT_EQ(params["compute_threads"]["torch"], 1);
    EXPECT_LE(params["compute_threads"]["blas"].get<int>(), 1);  // 0: not OpenBLAS
    fs::remove_all(dir);
}

// --threads 1 took other kernels than --threads 2 (1x1 convolutions through OpenBLAS, whose own
// thread count OMP_NUM_THREADS set): three different GraphMLs came out of these settings.
TEST_F(SamReadDeterminism, SketchThreadsAndEnvironmentDoNotChangeBytes) {
    const std::string args =
        "--type sketch " + (maps() / "sketch" / "sketch_200000.png").string() + " --scores @scores.png --draw @sam.svg";
    expect_same("sketch_threads", args,
                {{1, unset}, {2, unset}, {4, unset}, {1, omp("1")}, {1, omp("4")}, {2, omp("1")}});
}

// The floor-plan model averages 8 test-time views (32 dense passes run side by side).
TEST_F(SamReadDeterminism, FloorplanEightViewsThreadsDoNotChangeBytes) {
    const std::string args =
        "--type floorplan " + (maps() / "floorplan" / "floorplan_200000.png").string() + " --scores @scores.png";
    expect_same("floorplan_threads", args, {{1, omp("1")}, {4, unset}, {3, Env{std::string("2"), std::string("2")}}});
}

// Edges on the annotated nodes in batches of 4 nodes: many batches, shared out over 1, 2 or 3
// threads in different ways, decode to the same edges and scores.
TEST_F(SamReadDeterminism, EdgeBatchesThreadsDoNotChangeBytes) {
    const std::string args = "--type sketch " + (maps() / "sketch" / "sketch_200000.png").string() + " --nodes-from " +
                             (maps() / "sketch" / "sketch_200000.graphml").string() + " --edge-batch 4";
    expect_same("edge_batches", args, {{1, omp("1")}, {2, unset}, {3, unset}});
}

// The per-patch reference scoring (batches of grid points) on the bundled example.
TEST_F(SamReadDeterminism, PerPatchThreadsDoNotChangeBytes) {
    const std::string args = "--type sketch --stage nodes --per-patch --grid-step 10 " +
                             (fs::path(test::source_dir) / "examples" / "cross" / "cross.png").string() +
                             " --scores @scores.png";
    expect_same("per_patch", args, {{1, unset}, {2, omp("1")}, {4, unset}});
}

}  // namespace
}  // namespace sam
