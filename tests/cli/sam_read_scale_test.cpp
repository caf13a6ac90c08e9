// The scale test of issue 15 section 1: generated floor-plans (test seeds 200000+) resampled to
// 0.25x, 0.5x, 2x and 4x (io::resample, the ground truth's positions scaled the same), read with
// `sam-read --px-per-metre` set to the map's true px/m times the factor, score end to end (A)
// within .05 of the read at the map's own size (also with --px-per-metre). Radius 20 px times
// the factor: the same ground distance at every size.
//
// A few small maps by default (CI). For the figures of eval/README.md, eval/map_scale.sh runs it
// with SAM_SCALE_TEST_MAPS=N (maps from seed 200000) and SAM_SCALE_TEST_REPORT=FILE (a table of
// (A) and (C) per factor, with the reads as given beside them); SAM_SCALE_TEST_ERRORS=0.8,1.25
// also reads the maps at their own size with --px-per-metre off by those factors (how well an
// estimate of the scale would have to do); SAM_SCALE_TEST_ARGS sets extra sam-read options
// (default "--road-model none": the node and edge networks).
//
// The test reads through the networks, not the floor-plan road model that --type floorplan
// uses by default: measured on these 3 maps, the road read holds up when a map is shrunk to the
// native scale ((A) F1 .845 at 1x, .820 at 2x and 4x) but not when it is enlarged (.698 at 0.5x,
// .373 at 0.25x, where the 7.4 px/m map enlarged 5x gives no road at all): the blurred walls of
// an enlarged map are neither the centre-line network's input nor dark enough for the free
// space. A known limit of the road read (eval/README.md), not of --px-per-metre.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sam/eval/evaluate.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"
#include "sam/io/map_list.hpp"
#include "sam_test_paths.hpp"
#include "tool_runner.hpp"

namespace sam {
namespace {

namespace fs = std::filesystem;

int env_int(const char* name, int fallback) {
    const char* v = std::getenv(name);
    return v && *v ? std::atoi(v) : fallback;
}

// Pixels per metre of a generated map: its geotransform's pixel size (sam-synth records it).
double px_per_metre(const Sam& gt) {
    const auto& g = *gt.props().geotransform;
    return 1.0 / std::sqrt(std::abs(g[1] * g[5] - g[2] * g[4]));
}

std::string number(double v) {
    std::ostringstream s;
    s << std::setprecision(10) << v;
    return s.str();
}

struct Figures {
    eval::TaskCounts counts;
    std::string text() const {
        std::ostringstream s;
        s << std::fixed << std::setprecision(3) << counts.nodes.precision() << "/" << counts.nodes.recall() << " "
          << counts.nodes.f1() << " | " << counts.behaviours.precision() << "/" << counts.behaviours.recall() << " "
          << counts.behaviours.f1();
        return s.str();
    }
};

TEST(SamReadScale, PxPerMetreKeepsTheReadAcrossSixteenfold) {
    const int maps = env_int("SAM_SCALE_TEST_MAPS", 3);
    const int first = env_int("SAM_SCALE_TEST_SEED", 200000);
    const bool as_given = env_int("SAM_SCALE_TEST_AS_GIVEN", 0) != 0;
    const char* report = std::getenv("SAM_SCALE_TEST_REPORT");
    const std::string args = std::getenv("SAM_SCALE_TEST_ARGS") ? std::getenv("SAM_SCALE_TEST_ARGS") : "--road-model none";
    std::vector<double> errors;
    if (const char* e = std::getenv("SAM_SCALE_TEST_ERRORS")) {
        std::stringstream list(e);
        for (std::string item; std::getline(list, item, ',');) errors.push_back(std::stod(item));
    }
    std::map<double, Figures> off;
    const fs::path dir = fs::path(test::binary_dir) / "scratch" / ("sam_read_scale_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    auto r = test::run_tool("sam-synth", "--type floorplan --seed " + std::to_string(first) + " --count " + std::to_string(maps) +
                                             " --out " + (dir / "maps").string() + " -q");
    ASSERT_EQ(r.rc, 0) << r.err;

    const std::vector<double> factors = {1, 0.25, 0.5, 2, 4};
    std::map<double, Figures> with_ppm, given;
    std::ostringstream scales;
    for (int i = 0; i < maps; ++i) {
        std::ostringstream stem;
        stem << "floorplan_" << std::setw(6) << std::setfill('0') << first + i;
        const cv::Mat image = io::read_image((dir / "maps" / (stem.str() + ".png")).string());
        const Sam truth = io::read_graphml((dir / "maps" / (stem.str() + ".graphml")).string());
        ASSERT_TRUE(truth.props().geotransform.has_value()) << stem.str();
        const double ppm = px_per_metre(truth);
        scales << " " << stem.str() << " " << std::fixed << std::setprecision(2) << ppm << " px/m";
        for (double f : factors) {
            const std::string name = stem.str() + "_x" + number(f);
            const fs::path png = dir / (name + ".png"), gt_file = dir / (name + ".gt.graphml");
            Sam gt = truth;
            if (f != 1) {
                const cv::Mat scaled = io::resample(image, f);
                io::write_image(scaled, png.string());
                io::scale_positions(gt, f, scaled.size());
            } else {
                io::write_image(image, png.string());
            }
            io::write_graphml(gt, gt_file.string());
            eval::EvalOptions eo;
            eo.radius = 20.0 * f;
            auto read = [&](const std::string& extra, const std::string& out) {
                const auto rr = test::run_tool("sam-read", "--type floorplan --threads 2 -q " + args + " --destinations " + gt_file.string() + " " +
                                                               png.string() + " -o " + out + " " + extra);
                EXPECT_EQ(rr.rc, 0) << name << " " << extra << ": " << rr.err;
                if (rr.rc != 0) return eval::evaluate(Sam{}, gt, eo).counts;  // a failed read finds nothing; the others go on
                return eval::evaluate(io::read_graphml(out), gt, eo).counts;
            };
            with_ppm[f].counts += read("--px-per-metre " + number(ppm * f), (dir / (name + ".ppm.graphml")).string());
            if (as_given) given[f].counts += read("", (dir / (name + ".given.graphml")).string());
            if (f == 1)
                for (double e : errors)
                    off[e].counts += read("--px-per-metre " + number(ppm * e), (dir / (name + ".off" + number(e) + ".graphml")).string());
        }
    }
    std::ostringstream table;
    table << "maps:" << scales.str() << (args.empty() ? "" : "; sam-read " + args) << "\n"
          << "factor | --px-per-metre: (A) P/R F1 | (C) P/R F1" << (as_given ? " || as given: (A) P/R F1 | (C) P/R F1" : "") << "\n";
    for (double f : factors)
        table << number(f) << "x | " << with_ppm[f].text() << (as_given ? " || " + given[f].text() : std::string()) << "\n";
    for (double e : errors) table << "own size, --px-per-metre x " << number(e) << " | " << off[e].text() << "\n";
    std::cout << table.str();
    if (report) std::ofstream(report) << table.str();
    const double native = with_ppm[1].counts.nodes.f1();
    EXPECT_GT(native, 0.3) << "the native-size read itself must find changepoints\n" << table.str();
    for (double f : factors)
        EXPECT_NEAR(with_ppm[f].counts.nodes.f1(), native, 0.05) << "at " << f << "x\n" << table.str();
    fs::remove_all(dir);
}

}  // namespace
}  // namespace sam
