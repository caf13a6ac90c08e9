// Gates, the table and the JSON document of a multi-map report.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sam/error.hpp"
#include "sam/eval/report.hpp"
#include "sam_fixture.hpp"

namespace sam::eval {
namespace {

TEST(Gate, Parses) {
    const Gate g = parse_gate("A=0.8, b=0.7", "--min-precision");
    EXPECT_EQ(*g.a, 0.8);
    EXPECT_EQ(*g.b, 0.7);
    EXPECT_FALSE(g.c);
    EXPECT_EQ(*parse_gate("C=1", "x").c, 1.0);
    for (const char* bad : {"", "A", "A=", "D=0.5", "A=1.5", "A=-0.1", "A=0.5x", "A=nan", "A=0.5,A=0.6", "A=inf"})
        EXPECT_THROW(parse_gate(bad, "--min-recall"), UsageError) << bad;
    try {
        parse_gate("D=0.5", "--min-recall");
    } catch (const UsageError& e) {
        EXPECT_NE(std::string(e.what()).find("--min-recall"), std::string::npos);
    }
}

TEST(Gate, MissedThresholds) {
    TaskCounts t;
    t.nodes = {4, 5, 8};      // P 0.8, R 0.5
    t.edges = {7, 10, 10};    // 0.7
    t.behaviours = {0, 0, 0};  // empty: 1.0
    Thresholds th;
    th.precision.a = 0.8;  // exactly met
    th.precision.b = 0.71;
    th.recall.a = 0.5;
    th.recall.c = 1.0;
    auto missed = missed_thresholds(t, th);
    ASSERT_EQ(missed.size(), 1u);
    EXPECT_NE(missed[0].find("(B) edges precision 0.700 < 0.710"), std::string::npos) << missed[0];
    th.f1.a = 0.62;  // F1(A) = 2*0.8*0.5/1.3 = 0.615
    missed = missed_thresholds(t, th);
    ASSERT_EQ(missed.size(), 2u);
    EXPECT_NE(missed[1].find("F1"), std::string::npos);
}

TEST(Report, TableAndJson) {
    const Sam gt = test::lattice_sam();
    Sam pred = gt;
    boost::remove_edge(pred.edges()[0], pred.graph());
    Report r;
    r.edge_mode = EdgeMode::end_to_end;
    add_map(r, "same", "a.graphml", "a.graphml", evaluate(gt, gt));
    add_map(r, "one-edge-less", "b.graphml", "a.graphml", evaluate(pred, gt));
    add_map(r, "empty", "e.graphml", "e.graphml", evaluate(Sam(), Sam()));
    r.thresholds.recall.b = 0.999;
    check_thresholds(r);
    ASSERT_EQ(r.failures.size(), 1u);

    const std::string table = format_table(r);
    EXPECT_NE(table.find("TOTAL (3 maps)"), std::string::npos) << table;
    EXPECT_NE(table.find("one-edge-less"), std::string::npos);
    EXPECT_NE(table.find("(C) edges + behaviour"), std::string::npos);
    EXPECT_NE(table.find("    75    75    76"), std::string::npos) << table;

    const std::string text = to_json(r);
    EXPECT_EQ(text.find("NaN"), std::string::npos);
    EXPECT_EQ(text.find("null"), std::string::npos);
    const auto j = nlohmann::json::parse(text);
    EXPECT_EQ(j["edge_mode"], "end-to-end");
    ASSERT_EQ(j["maps"].size(), 3u);
    EXPECT_EQ(j["maps"][1]["B"]["tp"], test::lattice_edges - 1);
    EXPECT_EQ(j["maps"][1]["B"]["predicted"], test::lattice_edges - 1);
    EXPECT_EQ(j["maps"][2]["A"]["precision"], 1.0);
    EXPECT_EQ(j["maps"][0]["radius"], 20.0);
    EXPECT_EQ(j["total"]["B"]["annotated"], 2 * test::lattice_edges);
    EXPECT_EQ(j["total"]["A"]["f1"], 1.0);
    EXPECT_EQ(j["thresholds"]["passed"], false);
    EXPECT_EQ(j["thresholds"]["min_recall"]["B"], 0.999);
    EXPECT_EQ(j["thresholds"]["failures"].size(), 1u);
}

}  // namespace
}  // namespace sam::eval
