// sam-model as a command (issue 13): `info` prints a card as text and as JSON, refuses a damaged
// model naming it; `recard` amends a card and keeps the weights.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../io/test_util.hpp"
#include "sam/io/file.hpp"
#include "sam/io/model_card.hpp"
#include "tool_runner.hpp"

namespace sam {
namespace {

namespace fs = std::filesystem;
using test::run_tool;

std::string bundled(const std::string& file) { return (fs::path(test::source_dir) / "models" / file).string(); }

TEST(SamModelCli, InfoPrintsTheCard) {
    const auto r = run_tool("sam-model", "info " + bundled("sketch_node.pt"), {}, "sam_model");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(r.err, "");
    for (const char* want : {"type:           node, sketch maps\n", "date:           2026-12-13\n", "licence:        None granted.",
                             "intended use:   Research:", "limitations:", "training data:  5 reference hand-drawn sketches",
                             "validation:     (A) nodes precision 0.820 recall 0.814 on 10 maps",
                             "weights:        171894 bytes, FNV-1a 64 1bbc3fac7acc5647\n"})
        EXPECT_NE(r.out.find(want), std::string::npos) << want << "\n" << r.out;
    const auto g = run_tool("sam-model", "info " + bundled("gln_sls_aug.gln"), {}, "sam_model");
    ASSERT_EQ(g.rc, 0) << g.err;
    EXPECT_NE(g.out.find("type:           gln, variant sls-aug\n"), std::string::npos) << g.out;
}

TEST(SamModelCli, InfoJsonIsTheRawCard) {
    const std::string path = bundled("satellite_edge.pt");
    const auto r = run_tool("sam-model", "info --json " + path, {}, "sam_model");
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto card = nlohmann::json::parse(r.out);
    const std::string bytes = io::read_all(path);
    EXPECT_EQ(card, io::parse_model_envelope(bytes, path).card);
    EXPECT_EQ(card["training_data"]["validation"], nlohmann::json::array({"TuasSouth3"}));
    // stdin works too
    const auto s = run_tool("sam-model", "info --json -", bytes, "sam_model");
    EXPECT_EQ(s.rc, 0) << s.err;
    EXPECT_EQ(s.out, r.out);
}

TEST(SamModelCli, InfoRefusesDamagedModelsAndBadUsage) {
    const auto dir = test::scratch_dir("sam_model_cli_" + std::to_string(::getpid()));
    std::string bytes = io::read_all(bundled("gln_heu.gln"));
    bytes.back() ^= 1;
    test::write_text(dir / "damaged.gln", bytes);
    const auto r = run_tool("sam-model", "info " + (dir / "damaged.gln").string(), {}, "sam_model");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("damaged.gln"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("checksum"), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "");
    test::write_text(dir / "text.pt", "hello\n");
    EXPECT_EQ(run_tool("sam-model", "info " + (dir / "text.pt").string(), {}, "sam_model").rc, 1);
    EXPECT_EQ(run_tool("sam-model", "info " + (dir / "missing.pt").string(), {}, "sam_model").rc, 1);
    EXPECT_EQ(run_tool("sam-model", "info", {}, "sam_model").rc, 2);
    EXPECT_EQ(run_tool("sam-model", "info --bogus " + bundled("gln_heu.gln"), {}, "sam_model").rc, 2);
    fs::remove_all(dir);
}

TEST(SamModelCli, RecardAmendsTheCardAndKeepsTheWeights) {
    const auto dir = test::scratch_dir("sam_model_recard_" + std::to_string(::getpid()));
    const std::string in = bundled("floorplan_node.pt");
    test::write_text(dir / "patch.json", R"({"licence": "CC0-1.0", "limitations": null})");
    const std::string out = (dir / "out.pt").string();
    auto r = run_tool("sam-model", "recard " + in + " --patch " + (dir / "patch.json").string() + " -o " + out, {}, "sam_model");
    ASSERT_EQ(r.rc, 0) << r.err;
    const std::string a = io::read_all(in), b = io::read_all(out);
    const auto ea = io::parse_model_envelope(a, "in"), eb = io::parse_model_envelope(b, "out");
    EXPECT_EQ(a.substr(ea.weights_offset), b.substr(eb.weights_offset));
    EXPECT_EQ(eb.card["licence"], "CC0-1.0");
    EXPECT_FALSE(eb.card.contains("limitations"));
    EXPECT_EQ(eb.card["validation"], ea.card["validation"]);
    const auto info = run_tool("sam-model", "info " + out, {}, "sam_model");
    EXPECT_NE(info.out.find("licence:        CC0-1.0\n"), std::string::npos) << info.out;
    // An existing output needs --overwrite (exit 1, as in every tool); a patch on the weights is refused.
    r = run_tool("sam-model", "recard " + in + " --patch " + (dir / "patch.json").string() + " -o " + out, {}, "sam_model");
    EXPECT_EQ(r.rc, 1) << r.err;
    test::write_text(dir / "bad.json", R"({"weights_fnv1a64": "0000000000000000"})");
    r = run_tool("sam-model", "recard " + in + " --patch " + (dir / "bad.json").string() + " -o " + (dir / "x.pt").string(),
                 {}, "sam_model");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "x.pt"));
    fs::remove_all(dir);
}

}  // namespace
}  // namespace sam
