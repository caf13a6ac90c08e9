#include "sam/io/reference_json.hpp"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sam/error.hpp"
#include "sam/graph/geometry.hpp"
#include "sam/graph/validate.hpp"
#include "sam/io/image.hpp"
#include "test_util.hpp"

namespace sam {
namespace {

struct RefMap {
    const char* path;  // below the reference folder, without _graph.json
    const char* ext;
    int width, height, nodes, changepoints, edges, left, forward, right;
};

// The table in ../shared/data/reference/README.md.
const RefMap ref_maps[] = {
    {"hand_drawn/AS6_L4", ".jpeg", 997, 389, 16, 11, 34, 8, 22, 4},
    {"hand_drawn/AS6_L5", ".jpeg", 997, 396, 22, 15, 50, 10, 32, 8},
    {"hand_drawn/COM2_L1", ".jpeg", 997, 395, 37, 26, 92, 20, 52, 20},
    {"hand_drawn/COM2_L2", ".jpeg", 997, 396, 38, 29, 94, 21, 52, 21},
    {"hand_drawn/COM2_L3", ".jpeg", 997, 395, 17, 12, 38, 8, 22, 8},
    {"hand_drawn/COM3_L2", ".jpeg", 868, 868, 49, 37, 134, 31, 73, 30},
    {"hand_drawn/ICUBE_L3", ".jpeg", 997, 394, 50, 38, 138, 39, 60, 39},
    {"satmap/TuasSouth1", ".png", 473, 473, 94, 80, 270, 62, 146, 62},
    {"satmap/TuasSouth2", ".png", 733, 478, 84, 73, 252, 57, 138, 57},
    {"satmap/TuasSouth3", ".png", 580, 478, 108, 98, 328, 74, 180, 74},
};

Sam import_map(const RefMap& m) {
    const auto base = std::filesystem::path(test::reference_dir) / m.path;
    const auto size = io::image_size(base.string() + m.ext);
    io::ReferenceImportOptions opt;
    opt.image_width = size.width;
    opt.image_height = size.height;
    opt.image = base.filename().string() + m.ext;
    return io::read_reference_json(base.string() + "_graph.json", opt);
}

TEST(ReferenceJsonTest, ImportsEveryReferenceMapWithTheDocumentedCounts) {
    if (!test::have_reference()) GTEST_SKIP() << "reference maps not found at " << test::reference_dir;
    for (const auto& m : ref_maps) {
        SCOPED_TRACE(m.path);
        const Sam sam = import_map(m);
        EXPECT_EQ(sam.props().image_width, m.width);
        EXPECT_EQ(sam.props().image_height, m.height);
        EXPECT_EQ(sam.num_nodes(), static_cast<std::size_t>(m.nodes));
        EXPECT_EQ(sam.count(NodeKind::changepoint), static_cast<std::size_t>(m.changepoints));
        EXPECT_EQ(sam.num_edges(), static_cast<std::size_t>(m.edges));
        int counts[3] = {0, 0, 0};
        for (auto e : sam.edges()) ++counts[sam.edge(e).behaviour];
        EXPECT_EQ(counts[0], m.left);
        EXPECT_EQ(counts[1], m.forward);
        EXPECT_EQ(counts[2], m.right);
        // Every node inside the image after the flip.
        ValidationOptions opt;
        const auto report = validate(sam, opt);
        for (const auto& i : report.issues) EXPECT_NE(i.code, "outside-image") << i.where << ": " << i.message;
    }
}

// The vertical flip: turn-left must be counter-clockwise of the slot's go-forward heading in
// the upright image. Getting the flip wrong mirrors every turn and this drops to ~0%.
TEST(ReferenceJsonTest, TurnLabelsAgreeWithGeometry) {
    if (!test::have_reference()) GTEST_SKIP() << "reference maps not found at " << test::reference_dir;
    int agree = 0, total = 0;
    for (const auto& m : ref_maps) {
        const Sam sam = import_map(m);
        const auto& set = sam.behaviours();
        const int fwd = set.index_of("go-forward"), left = set.index_of("turn-left");
        int map_agree = 0, map_total = 0;
        for (auto e : sam.edges()) {
            const auto& ep = sam.edge(e);
            if (ep.behaviour == fwd) continue;
            const auto u = sam.source(e), v = sam.target(e);
            const auto h = slot_heading(sam, u, ep.slot, fwd, 1 - ep.slot);
            if (!h) continue;
            const auto& a = sam.node(u);
            const auto& b = sam.node(v);
            // Cross product in the upright view (y up): positive = counter-clockwise = left.
            const double cross = h->dx * (-(b.y - a.y)) - (-h->dy) * (b.x - a.x);
            const bool is_left = cross > 0;
            map_agree += is_left == (ep.behaviour == left);
            ++map_total;
        }
        EXPECT_GT(map_total, 0) << m.path;
        agree += map_agree;
        total += map_total;
    }
    const double fraction = double(agree) / total;
    RecordProperty("turn_agreement", std::to_string(fraction));
    std::cerr << "turn edges agreeing with geometry: " << agree << " / " << total << " = " << fraction << "\n";
    EXPECT_GE(fraction, 0.95);
}

TEST(ReferenceJsonTest, ImportExportImportIsLossless) {
    if (!test::have_reference()) GTEST_SKIP() << "reference maps not found at " << test::reference_dir;
    for (const auto& m : ref_maps) {
        SCOPED_TRACE(m.path);
        const Sam first = import_map(m);
        const std::string json = io::to_reference_json(first);
        io::ReferenceImportOptions opt;
        opt.image_width = first.props().image_width;
        opt.image_height = first.props().image_height;
        opt.image = first.props().image;
        const Sam second = io::parse_reference_json(json, opt);
        ASSERT_EQ(second.num_nodes(), first.num_nodes());
        ASSERT_EQ(second.num_edges(), first.num_edges());
        for (auto v : first.nodes()) {
            EXPECT_EQ(second.node(v).id, first.node(v).id);
            EXPECT_EQ(second.node(v).kind, first.node(v).kind);
            // H - 1 - (H - 1 - y) is exact for these magnitudes; allow for the last bit anyway.
            EXPECT_NEAR(second.node(v).x, first.node(v).x, 1e-9);
            EXPECT_NEAR(second.node(v).y, first.node(v).y, 1e-9);
        }
        const auto e1 = first.edges(), e2 = second.edges();
        for (std::size_t i = 0; i < e1.size(); ++i) {
            EXPECT_EQ(first.source(e1[i]), second.source(e2[i]));
            EXPECT_EQ(first.target(e1[i]), second.target(e2[i]));
            EXPECT_EQ(first.edge(e1[i]).behaviour, second.edge(e2[i]).behaviour);
            EXPECT_EQ(first.edge(e1[i]).slot, second.edge(e2[i]).slot);
        }
        // And the exported JSON of the second import is the same text.
        EXPECT_EQ(io::to_reference_json(second), json);
    }
}

TEST(ReferenceJsonTest, FlipUsesImageHeight) {
    io::ReferenceImportOptions opt;
    opt.image_height = 100;
    const Sam sam = io::parse_reference_json(
        R"({"graph_node_pos": [[10, 0, 1, 0.5, -10], [20, 99, 2, 0.5, -0.1]], "graph_node_labels": [false, true],
            "graph_edges": [[0, 1, 1, 0], [1, 0, 1, 0]]})",
        opt);
    EXPECT_DOUBLE_EQ(sam.node(0).y, 99.0);
    EXPECT_DOUBLE_EQ(sam.node(1).y, 0.0);
    EXPECT_EQ(sam.node(1).kind, NodeKind::destination);
}

void expect_bad(const std::string& text, const std::string& needle) {
    io::ReferenceImportOptions opt;
    opt.image_height = 100;
    try {
        io::parse_reference_json(text, opt, "bad_graph.json");
        FAIL() << "no error for " << needle;
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("bad_graph.json"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
}

TEST(ReferenceJsonTest, MalformedInput) {
    expect_bad("", "malformed JSON");
    expect_bad("{\"graph_node_pos\": [", "malformed JSON");
    expect_bad("[]", "not a JSON object");
    expect_bad(R"({"graph_node_pos": [], "graph_node_labels": []})", "graph_edges");
    expect_bad(R"({"graph_node_pos": [[1,2]], "graph_node_labels": [], "graph_edges": []})", "graph_node_labels has 0");
    expect_bad(R"({"graph_node_pos": [["a",2]], "graph_node_labels": [true], "graph_edges": []})", "graph_node_pos[0]");
    expect_bad(R"({"graph_node_pos": [[1,2]], "graph_node_labels": [true], "graph_edges": [[0,5,1,0]]})", "target 5 is not a node id");
    expect_bad(R"({"graph_node_pos": [[1,2],[3,4]], "graph_node_labels": [true,false], "graph_edges": [[0,1,9,0]]})", "behaviour 9");
    // Checked before narrowing to int: 2^32 + 1 used to wrap to behaviour 1, slot 3e9 to a negative slot.
    expect_bad(R"({"graph_node_pos": [[1,2],[3,4]], "graph_node_labels": [true,false], "graph_edges": [[0,1,4294967297,0]]})",
               "behaviour 4294967297");
    expect_bad(R"({"graph_node_pos": [[1,2],[3,4]], "graph_node_labels": [true,false], "graph_edges": [[0,1,1,3000000000]]})",
               "heading slot 3000000000 is too large");
    io::ReferenceImportOptions no_height;
    EXPECT_THROW(io::parse_reference_json("{}", no_height), UsageError);
}

TEST(ReferenceJsonTest, ExportRefusesPositionsItCannotWrite) {
    Sam sam;
    sam.props().image_height = 100;
    sam.add_node(NodeKind::changepoint, std::nan(""), 5, "n0");
    try {
        io::to_reference_json(sam);  // used to write JSON null
        FAIL() << "no error for a NaN position";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("'n0'"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace sam
