#include "sam/io/graphml.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "sam/error.hpp"
#include "test_util.hpp"

namespace sam {
namespace {

Sam make_sample() {
    Sam sam;
    auto& gp = sam.props();
    gp.image = "map & <sketch>.png";
    gp.image_width = 997;
    gp.image_height = 389;
    gp.map_type = "sketch";
    gp.crs = "EPSG:32648";
    gp.geotransform = std::array<double, 6>{360000.5, 0.3, 0.0, 140000.25, 0.0, -0.3};
    gp.provenance = {"sam-test", "0.1.0", "models/sketch.pt", R"({"beta":0.99})"};
    gp.extra["osmnx_version"] = "1.3";
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 389.0);
    for (int i = 0; i < 12; ++i) {
        NodeProps n;
        n.kind = i % 4 == 3 ? NodeKind::destination : NodeKind::changepoint;
        n.x = u(rng) * 2.5;
        n.y = u(rng);
        if (i % 2) n.score = u(rng) / 389.0;
        if (i % 3 == 0) {
            n.geo_x = 103.6 + u(rng) * 1e-7;
            n.geo_y = 1.3 + u(rng) * 1e-9;
        }
        if (i == 5) n.extra["label"] = "Room \"5\"";
        sam.add_node(n);
    }
    for (int i = 0; i + 1 < 12; ++i) {
        EdgeProps e;
        e.behaviour = i % 3;
        e.slot = i % 2;
        if (i % 2) e.score = 0.1 * i + 1e-13;
        if (i % 4 == 0) e.scale = 201.0;
        if (i == 3) e.extra["osmid"] = "12345";
        sam.add_edge(i, i + 1, e);
    }
    return sam;
}

TEST(GraphmlTest, RoundTripIsByteExact) {
    const Sam sam = make_sample();
    const std::string first = io::to_graphml(sam);
    const Sam back = io::parse_graphml(first);
    const std::string second = io::to_graphml(back);
    EXPECT_EQ(first, second);
    const std::string third = io::to_graphml(io::parse_graphml(second));
    EXPECT_EQ(second, third);
    // Values survive exactly, not only their text.
    ASSERT_EQ(back.num_nodes(), sam.num_nodes());
    for (auto v : sam.nodes()) {
        EXPECT_EQ(back.node(v).x, sam.node(v).x);
        EXPECT_EQ(back.node(v).y, sam.node(v).y);
        EXPECT_EQ(back.node(v).score, sam.node(v).score);
        EXPECT_EQ(back.node(v).geo_x, sam.node(v).geo_x);
        EXPECT_EQ(back.node(v).kind, sam.node(v).kind);
    }
    EXPECT_EQ(back.props().geotransform, sam.props().geotransform);
    EXPECT_EQ(back.props().image, sam.props().image);
    EXPECT_EQ(back.props().provenance.parameters, sam.props().provenance.parameters);
    EXPECT_EQ(back.props().extra.at("osmnx_version"), "1.3");
    EXPECT_EQ(back.node(5).extra.at("label"), "Room \"5\"");
}

TEST(GraphmlTest, WhitespaceRoundTripsAndControlCharactersCannotBreakTheXml) {
    Sam sam = make_sample();
    sam.props().provenance.parameters = "line one\nline two\r\n\tindented";
    sam.node(2).extra["note"] = std::string("bell\a, escape\x1b, nul ") + '\0' + " end";
    sam.node(3).id = "id with \n newline";
    const std::string text = io::to_graphml(sam);
    for (const char c : text) {
        const auto u = static_cast<unsigned char>(c);
        EXPECT_TRUE(u >= 0x20 || c == '\n') << "raw control character " << int(u) << " in the XML";
    }
    const Sam back = io::parse_graphml(text);  // throws FormatError on invalid XML
    EXPECT_EQ(back.props().provenance.parameters, sam.props().provenance.parameters);
    EXPECT_EQ(back.node(3).id, "id with \n newline");
    EXPECT_EQ(back.node(2).extra.at("note"), "bell, escape, nul  end");
}

TEST(GraphmlTest, FormatDoubleIsShortestRoundTrip) {
    EXPECT_EQ(io::format_double(0.1), "0.1");
    EXPECT_EQ(io::format_double(310.39247311827955), "310.39247311827955");
    EXPECT_EQ(io::format_double(2.0), "2");
    const double v = std::nextafter(1.0, 2.0);
    EXPECT_EQ(std::strtod(io::format_double(v).c_str(), nullptr), v);
}

TEST(GraphmlTest, EdgeIdsAreUnique) {
    const std::string text = io::to_graphml(make_sample());
    std::set<std::string> ids;
    std::size_t pos = 0, count = 0;
    while ((pos = text.find("<edge id=\"", pos)) != std::string::npos) {
        pos += 10;
        ids.insert(text.substr(pos, text.find('"', pos) - pos));
        ++count;
    }
    EXPECT_EQ(ids.size(), count);
    EXPECT_EQ(count, 11u);
}

TEST(GraphmlTest, ForeignGraphmlWithUnknownAttributesLoads) {
    // As NetworkX would write it: other key ids, extra attributes, a default, ints for slot.
    const std::string text = R"(<?xml version='1.0' encoding='utf-8'?>
<graphml xmlns="http://graphml.graphdrawing.org/xmlns">
<key id="d0" for="node" attr.name="x" attr.type="double"/>
<key id="d1" for="node" attr.name="y" attr.type="double"/>
<key id="d2" for="node" attr.name="kind" attr.type="string"><default>changepoint</default></key>
<key id="d3" for="node" attr.name="colour" attr.type="string"/>
<key id="d4" for="edge" attr.name="behaviour" attr.type="string"/>
<key id="d5" for="edge" attr.name="weight" attr.type="double"/>
<graph edgedefault="directed">
<node id="a"><data key="d0">1.5</data><data key="d1">2</data><data key="d3">red</data></node>
<edge source="a" target="b"><data key="d4">2</data><data key="d5">3.5</data></edge>
<node id="b"><data key="d0">4</data><data key="d1">5</data><data key="d2">destination</data></node>
</graph></graphml>)";
    const Sam sam = io::parse_graphml(text, "foreign.graphml");
    ASSERT_EQ(sam.num_nodes(), 2u);
    ASSERT_EQ(sam.num_edges(), 1u);
    EXPECT_EQ(sam.node(0).kind, NodeKind::changepoint);
    EXPECT_EQ(sam.node(1).kind, NodeKind::destination);
    EXPECT_EQ(sam.node(0).extra.at("colour"), "red");
    const auto e = sam.edges().front();
    EXPECT_EQ(sam.edge(e).behaviour, 2);  // an index is accepted for the behaviour
    EXPECT_EQ(sam.edge(e).slot, 0);
    EXPECT_EQ(sam.edge(e).extra.at("weight"), "3.5");
    EXPECT_EQ(sam.edge(e).id, "e0");  // missing edge ids are assigned
}

void expect_format_error(const std::string& text, const std::string& needle) {
    try {
        io::parse_graphml(text, "bad.graphml");
        FAIL() << "no error for: " << needle;
    } catch (const FormatError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("bad.graphml"), std::string::npos) << what;
        EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
}

const char* head = R"(<?xml version="1.0"?>
<graphml xmlns="http://graphml.graphdrawing.org/xmlns">
<key id="x" for="node" attr.name="x" attr.type="double"/>
<key id="y" for="node" attr.name="y" attr.type="double"/>
<key id="b" for="edge" attr.name="behaviour" attr.type="string"/>
<graph edgedefault="directed">
)";

TEST(GraphmlTest, MalformedInputNamesFileLineAndFault) {
    expect_format_error("", "empty file");
    expect_format_error("<graphml><graph>", "malformed XML");
    expect_format_error(std::string(head) + "<node id=\"a\"><data key=\"x\">1</data>\n</node></graph></graphml>", ":7: node 'a' has no pixel position");
    expect_format_error(std::string(head) + "<node id=\"a\"><data key=\"x\">1</data><data key=\"y\">1</data></node>\n"
                        "<edge source=\"a\" target=\"zz\"><data key=\"b\">go-forward</data></edge></graph></graphml>",
                        ":8: edge a -> zz: target node 'zz' does not exist");
    expect_format_error(std::string(head) + "<node id=\"a\"><data key=\"x\">one</data><data key=\"y\">1</data></node></graph></graphml>",
                        "'one' is not a number");
    expect_format_error(std::string(head) + "<node id=\"a\"><data key=\"x\">1</data><data key=\"y\">1</data></node>"
                        "<edge source=\"a\" target=\"a\"><data key=\"b\">jump</data></edge></graph></graphml>",
                        "behaviour 'jump' is not in the behaviour set");
    expect_format_error(std::string(head) + "<node id=\"a\"><data key=\"nokey\">1</data></node></graph></graphml>", "undeclared key 'nokey'");
    expect_format_error("<?xml version=\"1.0\"?><graphml><graph edgedefault=\"undirected\"></graph></graphml>", "undirected");
    expect_format_error("<?xml version=\"1.0\"?><svg></svg>", "expected <graphml>");
    expect_format_error("<?xml version=\"1.0\"?><graphml></graphml>", "no <graph>");
    // Truncated file: cut a valid document in half.
    const std::string good = io::to_graphml(make_sample());
    expect_format_error(good.substr(0, good.size() / 2), "malformed XML");
}

TEST(GraphmlTest, EmptyGraphRoundTrips) {
    const std::string text = io::to_graphml(Sam{});
    const Sam sam = io::parse_graphml(text);
    EXPECT_EQ(sam.num_nodes(), 0u);
    EXPECT_EQ(io::to_graphml(sam), text);
}

TEST(GraphmlTest, MissingFileIsIoError) {
    EXPECT_THROW(io::read_graphml("/nonexistent/x.graphml"), IoError);
}

// NetworkX must load what we write (CI has python3-networkx, installed by scripts/install-deps).
TEST(GraphmlTest, LoadsInNetworkX) {
    if (std::system("/usr/bin/python3 -c 'import networkx' 2>/dev/null") != 0) GTEST_SKIP() << "python3-networkx not installed";
    const auto dir = test::scratch_dir("graphml_networkx");
    const auto file = dir / "sample.graphml";
    io::write_graphml(make_sample(), file.string());
    const auto script = dir / "check.py";
    test::write_text(script, R"(import sys, networkx as nx
g = nx.read_graphml(sys.argv[1])
assert g.is_directed()
assert g.number_of_nodes() == 12, g.number_of_nodes()
assert g.number_of_edges() == 11, g.number_of_edges()
n = g.nodes['n5']
assert isinstance(n['x'], float) and isinstance(n['y'], float)
assert n['label'] == 'Room "5"'
assert g.nodes['n3']['kind'] == 'destination'
e = g.edges['n3', 'n4']
assert e['behaviour'] in ('turn-left', 'go-forward', 'turn-right') and e['slot'] == 1 and e['osmid'] == '12345'
assert g.graph['image_width'] == 997 and g.graph['crs'] == 'EPSG:32648'
print('ok')
)");
    const std::string cmd = "/usr/bin/python3 " + script.string() + " " + file.string();
    EXPECT_EQ(std::system(cmd.c_str()), 0);
}

}  // namespace
}  // namespace sam
