// The browser editor's session: edit operations, all-or-nothing requests, undo/redo, the live
// validator, the junction helper, suggestions, and saving that refuses stale files.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "sam/edit/session.hpp"
#include "sam/graph/validate.hpp"
#include "sam/io/file.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/reference_json.hpp"
#include "../io/test_util.hpp"

namespace sam::edit {
namespace {

using nlohmann::json;

class SessionTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir = test::scratch_dir(std::string("edit_session/") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        out = (dir / "out.graphml").string();
    }
    Session make(Sam start = {}, SessionOptions o = {}) {
        o.map_name = "map.png";
        if (o.output.empty()) o.output = out;
        return Session(cv::Mat(200, 300, CV_8UC3, cv::Scalar(255, 255, 255)), std::move(start), o);
    }
    static json op(json j) { return json{{"ops", json::array({std::move(j)})}}; }

    std::filesystem::path dir;
    std::string out;
};

TEST_F(SessionTest, StartsFromNothingWithTheMapSize) {
    auto s = make();
    const json st = s.state();
    EXPECT_EQ(st["map"]["width"], 300);
    EXPECT_EQ(st["map"]["height"], 200);
    EXPECT_TRUE(st["nodes"].empty());
    ASSERT_EQ(st["issues"].size(), 1u);
    EXPECT_EQ(st["issues"][0]["code"], "empty-graph");
    EXPECT_FALSE(st["dirty"]);
    ASSERT_EQ(st["behaviours"].size(), 3u);
    EXPECT_EQ(st["behaviours"][0]["key"], "L");
    EXPECT_EQ(st["behaviours"][1]["key"], "F");
    EXPECT_EQ(st["behaviours"][2]["key"], "R");
}

TEST_F(SessionTest, AddsNodesAndAnEdgeWithItsReverse) {
    auto s = make();
    const json r = s.apply({{"ops",
                             {{{"op", "add-node"}, {"kind", "changepoint"}, {"x", 50}, {"y", 100}},
                              {{"op", "add-node"}, {"kind", "destination"}, {"x", 150}, {"y", 100}},
                              {{"op", "add-edge"}, {"src", "n0"}, {"dst", "n1"}, {"behaviour", "turn-left"}}}}});
    EXPECT_EQ(r["created"], json({"n0", "n1"}));
    const Sam& sam = s.sam();
    ASSERT_EQ(sam.num_edges(), 2u);
    const auto e = sam.find_edge(*sam.find_node("n0"), *sam.find_node("n1"));
    const auto back = sam.find_edge(*sam.find_node("n1"), *sam.find_node("n0"));
    ASSERT_TRUE(e && back);
    EXPECT_EQ(sam.behaviours().name(sam.edge(*e).behaviour), "turn-left");
    EXPECT_EQ(sam.behaviours().name(sam.edge(*back).behaviour), "turn-right");
    EXPECT_NE(sam.edge(*e).id, sam.edge(*back).id);
    EXPECT_TRUE(s.dirty());
    EXPECT_EQ(s.revision(), 1u);
    EXPECT_EQ(s.state()["undo"], 1);

    // Without the reverse.
    s.apply({{"ops",
              {{{"op", "add-node"}, {"kind", "changepoint"}, {"x", 50}, {"y", 150}},
               {{"op", "add-edge"}, {"src", "n0"}, {"dst", "n2"}, {"behaviour", "go-forward"}, {"reverse", false}}}}});
    EXPECT_EQ(s.sam().num_edges(), 3u);
    bool missing_reverse = false;
    const json st = s.state();  // (a temporary's member would dangle in the range-for)
    for (const auto& i : st["issues"]) missing_reverse = missing_reverse || i["code"] == "missing-reverse";
    EXPECT_TRUE(missing_reverse);
}

TEST_F(SessionTest, ARequestAppliesAllOrNothing) {
    auto s = make();
    s.apply(op({{"op", "add-node"}, {"kind", "changepoint"}, {"x", 10}, {"y", 10}}));
    const auto before = io::to_graphml(s.sam());
    EXPECT_THROW(s.apply({{"ops",
                           {{{"op", "add-node"}, {"kind", "changepoint"}, {"x", 20}, {"y", 20}},
                            {{"op", "move"}, {"id", "nope"}, {"x", 1}, {"y", 1}}}}}),
                 EditError);
    EXPECT_EQ(io::to_graphml(s.sam()), before);
    EXPECT_EQ(s.revision(), 1u);
    EXPECT_EQ(s.state()["undo"], 1);
}

TEST_F(SessionTest, RefusesBadRequestsWithAMessage) {
    auto s = make();
    s.apply({{"ops",
              {{{"op", "add-node"}, {"kind", "changepoint"}, {"x", 10}, {"y", 10}},
               {{"op", "add-node"}, {"kind", "changepoint"}, {"x", 40}, {"y", 10}},
               {{"op", "add-edge"}, {"src", "n0"}, {"dst", "n1"}, {"behaviour", "go-forward"}}}}});
    auto refused = [&](const json& request, const std::string& words) {
        try {
            s.apply(request);
        } catch (const EditError& e) {
            EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
            return;
        }
        ADD_FAILURE() << "accepted " << request.dump();
    };
    refused(json::array(), "JSON object");
    refused(json::object(), "\"ops\"");
    refused({{"ops", json::array()}}, "non-empty");
    refused(op({{"op", "frobnicate"}}), "unknown operation 'frobnicate'");
    refused(op({{"kind", "changepoint"}}), "\"op\"");
    refused(op({{"op", "add-node"}, {"kind", "changepoint"}, {"x", 1}}), "needs \"y\"");
    refused(op({{"op", "add-node"}, {"kind", "changepoint"}, {"x", "1"}, {"y", 1}}), "must be a number");
    refused(op({{"op", "add-node"}, {"kind", "room"}, {"x", 1}, {"y", 1}}), "changepoint or destination");
    refused(op({{"op", "add-node"}, {"kind", "changepoint"}, {"x", 300}, {"y", 1}}), "outside the 300 x 200 map");
    refused(op({{"op", "add-edge"}, {"src", "n0"}, {"dst", "n1"}, {"behaviour", "go-forward"}}), "exists already");
    refused(op({{"op", "add-edge"}, {"src", "n0"}, {"dst", "n0"}, {"behaviour", "go-forward"}}), "two different nodes");
    refused(op({{"op", "add-edge"}, {"src", "n1"}, {"dst", "n9"}, {"behaviour", "go-forward"}}), "node 'n9' does not exist");
    refused(op({{"op", "set-behaviour"}, {"src", "n0"}, {"dst", "n1"}, {"behaviour", "jump"}}), "'jump' is not a behaviour");
    refused(op({{"op", "delete-edge"}, {"src", "n0"}, {"dst", "n0"}}), "does not exist");
    refused(op({{"op", "set-behaviour"}, {"src", "n0"}, {"dst", "n1"}, {"behaviour", "go-forward"}, {"reverse", 1}}), "true or false");
    refused(op({{"op", "junction"}, {"x", 100}, {"y", 100}, {"arms", {{150, 100}}}}), "at least 2 arms");
    refused(op({{"op", "junction"}, {"x", 100}, {"y", 100}, {"arms", {{150, 100}, {160, 101}}}}), "same way");
    refused(op({{"op", "junction"}, {"x", 100}, {"y", 100}, {"arms", "north"}}), "[x, y] points");
    refused({{"ops", json::array({{{"op", "bidirectional"}}})}, {"rev", 0}}, "another tab");
    EXPECT_EQ(s.revision(), 1u);
    // The current revision is accepted.
    s.apply({{"ops", json::array({{{"op", "bidirectional"}}})}, {"rev", 1}});
    EXPECT_EQ(s.revision(), 2u);
}

TEST_F(SessionTest, UndoAndRedoStepThroughRequests) {
    auto s = make();
    s.apply(op({{"op", "add-node"}, {"kind", "changepoint"}, {"x", 10}, {"y", 10}}));
    s.apply(op({{"op", "move"}, {"id", "n0"}, {"x", 30}, {"y", 40}}));
    EXPECT_EQ(s.sam().node(0).x, 30);
    ASSERT_TRUE(s.undo());
    EXPECT_EQ(s.sam().node(0).x, 10);
    ASSERT_TRUE(s.undo());
    EXPECT_EQ(s.sam().num_nodes(), 0u);
    EXPECT_FALSE(s.undo());
    ASSERT_TRUE(s.redo());
    EXPECT_EQ(s.sam().num_nodes(), 1u);
    EXPECT_EQ(s.state()["redo"], 1);
    // A new edit drops what could be redone.
    s.apply(op({{"op", "set-kind"}, {"id", "n0"}, {"kind", "destination"}}));
    EXPECT_FALSE(s.redo());
    EXPECT_EQ(s.sam().node(0).kind, NodeKind::destination);
}

TEST_F(SessionTest, DeletesAndRelabels) {
    auto s = make();
    s.apply({{"ops",
              {{{"op", "add-node"}, {"kind", "changepoint"}, {"x", 10}, {"y", 10}},
               {{"op", "add-node"}, {"kind", "changepoint"}, {"x", 60}, {"y", 10}},
               {{"op", "add-node"}, {"kind", "changepoint"}, {"x", 60}, {"y", 60}},
               {{"op", "add-edge"}, {"src", "n0"}, {"dst", "n1"}, {"behaviour", "go-forward"}},
               {{"op", "add-edge"}, {"src", "n1"}, {"dst", "n2"}, {"behaviour", "go-forward"}}}}});
    ASSERT_EQ(s.sam().num_edges(), 4u);
    s.apply(op({{"op", "set-behaviour"}, {"src", "n1"}, {"dst", "n2"}, {"behaviour", "turn-right"}}));
    const Sam& a = s.sam();
    EXPECT_EQ(a.edge(*a.find_edge(*a.find_node("n1"), *a.find_node("n2"))).behaviour, 2);
    EXPECT_EQ(a.edge(*a.find_edge(*a.find_node("n2"), *a.find_node("n1"))).behaviour, 0);
    s.apply(op({{"op", "delete-edge"}, {"src", "n0"}, {"dst", "n1"}, {"reverse", true}}));
    EXPECT_EQ(s.sam().num_edges(), 2u);
    s.apply(op({{"op", "delete-node"}, {"id", "n2"}}));
    EXPECT_EQ(s.sam().num_nodes(), 2u);
    EXPECT_EQ(s.sam().num_edges(), 0u);
    // New ids never repeat one in use.
    s.apply(op({{"op", "add-node"}, {"kind", "changepoint"}, {"x", 5}, {"y", 5}}));
    std::set<std::string> ids;
    for (auto v : s.sam().nodes()) EXPECT_TRUE(ids.insert(s.sam().node(v).id).second);
}

TEST_F(SessionTest, JunctionHelperPlacesArmsAndTheirTurns) {
    auto s = make();
    const json r = s.apply(op({{"op", "junction"},
                               {"x", 150},
                               {"y", 100},
                               {"arms", {{50, 100}, {250, 100}, {150, 20}, {150, 190}}},
                               {"distance", 20}}));
    ASSERT_EQ(r["created"].size(), 4u);
    const Sam& sam = s.sam();
    ASSERT_EQ(sam.num_nodes(), 4u);
    ASSERT_EQ(sam.num_edges(), 12u);
    for (auto v : sam.nodes()) EXPECT_NEAR(std::hypot(sam.node(v).x - 150, sam.node(v).y - 100), 20.0, 1e-9);
    auto at = [&](double x, double y) {
        for (auto v : sam.nodes())
            if (std::abs(sam.node(v).x - x) < 1e-6 && std::abs(sam.node(v).y - y) < 1e-6) return v;
        throw std::runtime_error("no node there");
    };
    const auto west = at(130, 100), east = at(170, 100), north = at(150, 80), south = at(150, 120);
    auto beh = [&](NodeId a, NodeId b) { return sam.behaviours().name(sam.edge(*sam.find_edge(a, b)).behaviour); };
    // Arriving from the west, heading east (north is up the image).
    EXPECT_EQ(beh(west, east), "go-forward");
    EXPECT_EQ(beh(west, north), "turn-left");
    EXPECT_EQ(beh(west, south), "turn-right");
    EXPECT_EQ(beh(north, west), "turn-right");
    EXPECT_TRUE(validate(sam).valid()) << validate(sam).to_text();
    // Default distance: the usual one of the map.
    EXPECT_NEAR(usual_arm_distance(sam), 20.0, 1e-9);
}

TEST_F(SessionTest, SuggestsTheBehaviourFromTheGeometry) {
    auto s = make();
    s.apply({{"ops",
              {{{"op", "add-node"}, {"kind", "changepoint"}, {"x", 10}, {"y", 100}},
               {{"op", "add-node"}, {"kind", "changepoint"}, {"x", 100}, {"y", 100}},
               {{"op", "add-node"}, {"kind", "changepoint"}, {"x", 110}, {"y", 20}},
               {{"op", "add-node"}, {"kind", "changepoint"}, {"x", 200}, {"y", 104}}}}});
    // Nothing known at n1 yet: go-forward.
    EXPECT_EQ(s.suggest("n1", "n2").basis, "none");
    s.apply(op({{"op", "add-edge"}, {"src", "n0"}, {"dst", "n1"}, {"behaviour", "go-forward"}, {"reverse", false}}));
    // The robot arrives at n1 heading east: n2 lies up the image, to the left.
    auto g = s.suggest("n1", "n2");
    EXPECT_EQ(g.basis, "arrival");
    EXPECT_EQ(s.sam().behaviours().name(g.behaviour), "turn-left");
    EXPECT_GT(g.turn_deg, 60);
    EXPECT_EQ(s.sam().behaviours().name(s.suggest("n1", "n3").behaviour), "go-forward");
    // add-edge with "suggest" takes it; n1 now has slot headings.
    s.apply(op({{"op", "add-edge"}, {"src", "n1"}, {"dst", "n3"}, {"behaviour", "suggest"}}));
    g = s.suggest("n1", "n2");
    EXPECT_EQ(g.basis, "slot-heading");
    EXPECT_EQ(s.sam().behaviours().name(g.behaviour), "turn-left");
    EXPECT_THROW(s.suggest("n1", "n1"), EditError);
    EXPECT_THROW(s.suggest("n1", "zz"), EditError);
}

TEST_F(SessionTest, ValidatorIssuesNameTheirNodesAndEdges) {
    auto s = make();
    s.apply({{"ops",
              {{{"op", "add-node"}, {"kind", "destination"}, {"x", 10}, {"y", 10}},
               {{"op", "add-node"}, {"kind", "changepoint"}, {"x", 60}, {"y", 10}},
               {{"op", "add-edge"}, {"src", "n1"}, {"dst", "n0"}, {"behaviour", "go-forward"}, {"reverse", false}}}}});
    bool dest = false, rev = false;
    const json st = s.state();
    for (const auto& i : st["issues"]) {
        if (i["code"] == "destination-out-degree") {
            dest = true;
            EXPECT_EQ(i["nodes"], json({"n0"}));
            EXPECT_EQ(i["edge"], "");
        }
        if (i["code"] == "missing-reverse") {
            rev = true;
            EXPECT_EQ(i["nodes"], json({"n1", "n0"}));
            EXPECT_FALSE(i["edge"].get<std::string>().empty());
        }
    }
    EXPECT_TRUE(dest);
    EXPECT_TRUE(rev);
}

TEST_F(SessionTest, SavesAtomicallyAndRefusesAFileChangedOnDisk) {
    auto s = make();
    s.apply({{"ops",
              {{{"op", "add-node"}, {"kind", "changepoint"}, {"x", 10}, {"y", 10}},
               {{"op", "add-node"}, {"kind", "changepoint"}, {"x", 60}, {"y", 10}},
               {{"op", "add-edge"}, {"src", "n0"}, {"dst", "n1"}, {"behaviour", "go-forward"}}}}});
    EXPECT_GT(s.save(), 0u);
    EXPECT_FALSE(s.dirty());
    const Sam back = io::read_graphml(out);
    EXPECT_EQ(back.num_nodes(), 2u);
    EXPECT_EQ(back.num_edges(), 2u);
    EXPECT_EQ(back.props().image_width, 300);
    EXPECT_EQ(back.props().image, "map.png");
    EXPECT_EQ(back.props().provenance.tool, "sam-annotate edit --serve");
    // Saved again with no change on disk: fine.
    s.apply(op({{"op", "move"}, {"id", "n1"}, {"x", 70}, {"y", 10}}));
    EXPECT_NO_THROW(s.save());
    // Someone else writes the file: refused, the file kept, until forced.
    io::write_all(out, "theirs\n");
    s.apply(op({{"op", "move"}, {"id", "n1"}, {"x", 80}, {"y", 10}}));
    try {
        s.save();
        ADD_FAILURE() << "saved over a file changed on disk";
    } catch (const StaleFileError& e) {
        EXPECT_NE(std::string(e.what()).find("changed on disk"), std::string::npos) << e.what();
    }
    EXPECT_EQ(io::read_all(out), "theirs\n");
    EXPECT_TRUE(s.dirty());
    EXPECT_NO_THROW(s.save(true));
    EXPECT_EQ(io::read_graphml(out).node(1).x, 80);
    // Removed on disk: refused too.
    std::filesystem::remove(out);
    EXPECT_THROW(s.save(), StaleFileError);
    // No temporary files left beside it.
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& f : std::filesystem::directory_iterator(dir)) ++files;
    EXPECT_EQ(files, 0u);
}

TEST_F(SessionTest, AnExistingOutputNeedsOverwriteAndIsTheBaseline) {
    io::write_all(out, "old\n");
    EXPECT_THROW(make(), EditError);
    SessionOptions o;
    o.overwrite = true;
    auto s = make({}, o);
    EXPECT_FALSE(s.state()["written"]);  // the output is some other file, not this document
    s.apply(op({{"op", "add-node"}, {"kind", "changepoint"}, {"x", 10}, {"y", 10}}));
    EXPECT_NO_THROW(s.save());  // the file as it was at start is what may be replaced
    EXPECT_TRUE(s.state()["written"]);
    o.start_is_output = true;  // editing a file in place: it holds the document from the start
    EXPECT_TRUE(make({}, o).state()["written"]);
}

TEST_F(SessionTest, SavesTheReferenceFormat) {
    SessionOptions o;
    o.format = SaveFormat::reference;
    o.output = (dir / "out.json").string();
    auto s = make({}, o);
    s.apply({{"ops",
              {{{"op", "add-node"}, {"kind", "changepoint"}, {"x", 10}, {"y", 30}},
               {{"op", "add-node"}, {"kind", "destination"}, {"x", 60}, {"y", 30}},
               {{"op", "add-edge"}, {"src", "n0"}, {"dst", "n1"}, {"behaviour", "go-forward"}}}}});
    s.save();
    io::ReferenceImportOptions ro;
    ro.image_width = 300;
    ro.image_height = 200;
    const Sam back = io::read_reference_json(o.output, ro);
    ASSERT_EQ(back.num_nodes(), 2u);
    EXPECT_NEAR(back.node(0).y, 30, 1e-9);
    EXPECT_EQ(back.node(1).kind, NodeKind::destination);
    EXPECT_EQ(back.num_edges(), 2u);
}

TEST_F(SessionTest, StartsFromASamAndChecksItsSize) {
    Sam sam;
    sam.props().image_width = 300;
    sam.props().image_height = 200;
    sam.add_node(NodeKind::changepoint, 5, 5, "a");
    auto s = make(sam);
    EXPECT_EQ(s.state()["nodes"][0]["id"], "a");
    sam.props().image_width = 301;
    EXPECT_THROW(make(sam), EditError);
}

TEST_F(SessionTest, OverlayIsTheDrawingWithoutMapOrLegend) {
    auto s = make();
    s.apply({{"ops",
              {{{"op", "add-node"}, {"kind", "changepoint"}, {"x", 10}, {"y", 10}},
               {{"op", "add-node"}, {"kind", "changepoint"}, {"x", 60}, {"y", 10}},
               {{"op", "add-edge"}, {"src", "n0"}, {"dst", "n1"}, {"behaviour", "turn-left"}}}}});
    const std::string svg = s.overlay_svg();
    EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
    EXPECT_EQ(svg.find("<image"), std::string::npos);
    EXPECT_EQ(svg.find("<rect"), std::string::npos);  // no background, no legend box
    EXPECT_NE(svg.find("#0072b2"), std::string::npos);  // turn-left's colour
    EXPECT_NE(svg.find("#d55e00"), std::string::npos);  // its reverse, turn-right
    EXPECT_EQ(svg, s.overlay_svg());                    // deterministic
}

}  // namespace
}  // namespace sam::edit
