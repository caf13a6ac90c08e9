// The drawing library: sizes, determinism, SVG well-formedness, styles present, bad input.
#include <cmath>
#include <filesystem>
#include <variant>

#include <expat.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "../eval/sam_fixture.hpp"
#include "../cli/tool_runner.hpp"
#include "../io/test_util.hpp"
#include "sam/draw/draw.hpp"
#include "sam/error.hpp"
#include "sam/io/image.hpp"
#include "sam/io/reference_json.hpp"

namespace sam::draw {
namespace {

// A plain map the lattice fits on: light corridors on grey.
cv::Mat lattice_map() {
    cv::Mat m(500, 600, CV_8UC3, cv::Scalar(200, 200, 200));
    for (int r = 0; r < 3; ++r) cv::line(m, {100, 100 + 100 * r}, {400, 100 + 100 * r}, cv::Scalar(255, 255, 255), 30);
    for (int c = 0; c < 4; ++c) cv::line(m, {100 + 100 * c, 100}, {100 + 100 * c, 300}, cv::Scalar(255, 255, 255), 30);
    return m;
}

// Pixels within tol of colour c (RGB).
int count_colour(const cv::Mat& img, Color c, int tol = 40) {
    cv::Mat mask;
    cv::inRange(img, cv::Scalar(std::max(0, c.b - tol), std::max(0, c.g - tol), std::max(0, c.r - tol)),
                cv::Scalar(std::min(255, c.b + tol), std::min(255, c.g + tol), std::min(255, c.r + tol)), mask);
    return cv::countNonZero(mask);
}

bool well_formed_xml(const std::string& text, std::string* error = nullptr) {
    XML_Parser p = XML_ParserCreate(nullptr);
    const bool ok = XML_Parse(p, text.data(), static_cast<int>(text.size()), 1) == XML_STATUS_OK;
    if (!ok && error) *error = std::string(XML_ErrorString(XML_GetErrorCode(p))) + " at line " + std::to_string(XML_GetCurrentLineNumber(p));
    XML_ParserFree(p);
    return ok;
}

std::size_t occurrences(const std::string& s, const std::string& what) {
    std::size_t n = 0;
    for (auto pos = s.find(what); pos != std::string::npos; pos = s.find(what, pos + 1)) ++n;
    return n;
}

// The picture of a map whose legend went into a margin: the map's size, wider or taller by
// at most the legend (diff legends are at most about 450 px wide and 250 px high).
bool map_with_margin(cv::Size picture, cv::Size map) {
    return (picture.height == map.height && picture.width >= map.width && picture.width <= map.width + 600) ||
           (picture.width >= map.width && picture.height > map.height && picture.height <= map.height + 400);
}

TEST(Draw, RasterHasTheMapSizeAndShowsEveryStyle) {
    const Sam sam = test::lattice_sam();
    const cv::Mat img = render_raster(sam_scene(lattice_map(), sam));
    EXPECT_EQ(img.cols, 600);
    EXPECT_EQ(img.rows, 500);
    EXPECT_EQ(img.type(), CV_8UC3);
    const auto& set = sam.behaviours();
    // Each behaviour has its own colour, and each is drawn.
    EXPECT_NE(behaviour_color(set, 0), behaviour_color(set, 1));
    EXPECT_NE(behaviour_color(set, 1), behaviour_color(set, 2));
    EXPECT_NE(behaviour_color(set, 0), behaviour_color(set, 2));
    for (int b = 0; b < 3; ++b) EXPECT_GT(count_colour(img, behaviour_color(set, b), 10), 100) << set.name(b);
    // Destinations are reddish purple diamonds.
    EXPECT_GT(count_colour(img, {204, 121, 167}, 10), 30);
    // The node at (200, 200) is a white disc with a dark ring.
    const cv::Vec3b centre = img.at<cv::Vec3b>(200, 200);
    EXPECT_GT(centre[0], 230);
    EXPECT_GT(count_colour(img(cv::Rect(195, 195, 11, 11)), {40, 40, 40}, 40), 8);
}

TEST(Draw, TwoWayEdgesAreOffsetApart) {
    // Along the middle of the horizontal edge (100,100)-(200,100) both directions are drawn,
    // one above and one below the centre line, with white between them.
    const cv::Mat img = render_raster(sam_scene(lattice_map(), test::lattice_sam()));
    const Color green = behaviour_color(BehaviourSet::decision(), 1);
    int green_above = 0, green_below = 0;
    for (int y = 95; y < 100; ++y) green_above += count_colour(img(cv::Rect(130, y, 1, 1)), green, 60);
    for (int y = 101; y < 106; ++y) green_below += count_colour(img(cv::Rect(130, y, 1, 1)), green, 60);
    EXPECT_GT(green_above, 0);
    EXPECT_GT(green_below, 0);
    EXPECT_GT(img.at<cv::Vec3b>(100, 130)[2], 150) << "a light gap between the two directions";
}

TEST(Draw, DeterministicBytes) {
    const Sam sam = test::lattice_sam();
    const cv::Mat map = lattice_map();
    EXPECT_EQ(encode_scene(sam_scene(map, sam), Format::png), encode_scene(sam_scene(map, sam), Format::png));
    EXPECT_EQ(encode_scene(sam_scene(map, sam), Format::svg), encode_scene(sam_scene(map, sam), Format::svg));
}

TEST(Draw, SvgIsWellFormedAndComplete) {
    const Sam sam = test::lattice_sam();
    DrawOptions o;
    o.title = "a <title> & \"quotes\"";
    o.labels = true;
    const std::string svg = encode_scene(sam_scene(lattice_map(), sam, o), Format::svg);
    std::string err;
    EXPECT_TRUE(well_formed_xml(svg, &err)) << err;
    EXPECT_NE(svg.find("width=\"600\" height=\"500\""), std::string::npos);
    EXPECT_NE(svg.find("data:image/png;base64,iVBORw0KGgo"), std::string::npos);  // the embedded map
    EXPECT_NE(svg.find("a &lt;title&gt; &amp; &quot;quotes&quot;"), std::string::npos);
    // One circle per changepoint (plus the legend's), one polygon per diamond and arrowhead.
    EXPECT_GE(occurrences(svg, "<circle"), test::lattice_changepoints);
    EXPECT_GE(occurrences(svg, "<polygon"), test::lattice_edges + 2);
    EXPECT_NE(svg.find(">go-forward (22)<"), std::string::npos) << "legend counts";
}

TEST(Draw, ScaleAndOptions) {
    const Sam sam = test::lattice_sam();
    DrawOptions o;
    o.scale = 2.0;
    const cv::Mat img = render_raster(sam_scene(lattice_map(), sam, o));
    EXPECT_EQ(img.cols, 1200);
    EXPECT_EQ(img.rows, 1000);
    o.scale = 0.0;
    EXPECT_THROW(sam_scene(lattice_map(), sam, o), UsageError);
    o = {};
    o.fade = 1.5;
    EXPECT_THROW(sam_scene(lattice_map(), sam, o), UsageError);
    o = {};
    o.line_scale = -1;
    EXPECT_THROW(sam_scene(lattice_map(), sam, o), UsageError);
    EXPECT_THROW(sam_scene(cv::Mat(), sam), std::invalid_argument);
    // Without the legend the top-right corner keeps the (faded) map.
    o = {};
    o.legend = false;
    const cv::Mat bare = render_raster(sam_scene(lattice_map(), sam, o));
    EXPECT_EQ(bare.at<cv::Vec3b>(10, 590), cv::Vec3b(225, 225, 225));
    // An empty SAM draws the map and the legend only.
    EXPECT_EQ(render_raster(sam_scene(lattice_map(), Sam())).cols, 600);
}

TEST(Draw, UnknownBehaviourSetsGetDistinctColours) {
    const BehaviourSet set({"turn-left", "go-forward", "turn-right", "u-turn", "stop"}, {2, 1, 0, 3, 4});
    std::set<std::string> colours;
    for (int b = 0; b < 5; ++b) colours.insert(to_hex(behaviour_color(set, b)));
    EXPECT_EQ(colours.size(), 5u);
}

TEST(DrawDiff, StylesAndCounts) {
    const Sam gt = test::lattice_sam();
    Sam pred = gt;
    pred.node(5).x += 25;                              // spurious + missed node, its edges spurious + missed
    pred.edge(pred.edges()[0]).behaviour = 0;          // wrong behaviour (was go-forward)
    const auto ev = eval::evaluate(pred, gt);
    const Scene sc = diff_scene(lattice_map(), pred, gt, ev);
    const cv::Mat img = render_raster(sc);
    EXPECT_TRUE(map_with_margin(img.size(), lattice_map().size())) << img.size();
    EXPECT_GT(count_colour(img, {0, 114, 178}, 10), 200);   // matched
    EXPECT_GT(count_colour(img, {213, 94, 0}, 10), 50);     // missed
    EXPECT_GT(count_colour(img, {204, 121, 167}, 10), 30);  // spurious
    EXPECT_GT(count_colour(img, {230, 159, 0}, 10), 20);    // wrong behaviour
    const std::string svg = render_svg(sc);
    std::string err;
    EXPECT_TRUE(well_formed_xml(svg, &err)) << err;
    EXPECT_NE(svg.find(">L/F<"), std::string::npos) << "wrong-behaviour label pred/GT";
    EXPECT_NE(svg.find("wrong behaviour: 1 edge"), std::string::npos);
    EXPECT_NE(svg.find(">P 0.917<"), std::string::npos) << "(A) precision 11/12";
    EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);
    // The evaluation must belong to the graphs.
    EXPECT_THROW(diff_scene(lattice_map(), gt, Sam(), ev), std::invalid_argument);
}

// A node far outside the map (a bad edit) costs no more to draw than one inside: the dashes,
// the legend's clutter samples and the raster shapes are clipped to the picture. At 1e9 px the
// diff used to take 73 s and 6.4 GB, plain drawing ran out of memory, and at 1e308 it looped.
TEST(Draw, FarOffNodesAreClippedNotWalked) {
    for (const double far : {1e308, 1e9, -1e12}) {
        SCOPED_TRACE(far);
        const Sam gt = test::lattice_sam();
        Sam pred = gt;
        pred.node(5).x = far;
        const cv::Mat map = lattice_map();
        EXPECT_EQ(render_raster(sam_scene(map, pred)).size(), map.size());
        const auto ev = eval::evaluate(pred, gt);
        EXPECT_TRUE(map_with_margin(render_raster(diff_scene(map, pred, gt, ev)).size(), map.size()));
        EXPECT_TRUE(map_with_margin(render_raster(diff_scene(map, gt, pred, eval::evaluate(gt, pred))).size(), map.size()));
        std::string error;
        EXPECT_TRUE(well_formed_xml(render_svg(diff_scene(map, pred, gt, ev)), &error)) << error;
    }
}

TEST(Draw, ClipSegment) {
    Vec2 a{-10, 5}, b{20, 5};
    ASSERT_TRUE(clip_segment(a, b, 0, 0, 10, 10));
    EXPECT_DOUBLE_EQ(a.x, 0);
    EXPECT_DOUBLE_EQ(b.x, 10);
    Vec2 c{-10, -10}, d{-5, 20};
    EXPECT_FALSE(clip_segment(c, d, 0, 0, 10, 10));
    Vec2 e{1e308, 5}, f{5, 5};
    ASSERT_TRUE(clip_segment(e, f, 0, 0, 10, 10));
    EXPECT_DOUBLE_EQ(e.x, 10);
    Vec2 g{std::nan(""), 1}, h{2, 2};
    EXPECT_FALSE(clip_segment(g, h, 0, 0, 10, 10));
}

TEST(DrawFiles, FormatsAndAtomicWrites) {
    EXPECT_EQ(format_for("a.png"), Format::png);
    EXPECT_EQ(format_for("a.PNG"), Format::png);
    EXPECT_EQ(format_for("b.svg"), Format::svg);
    EXPECT_EQ(format_for("-"), Format::png);
    EXPECT_THROW(format_for("c.jpg"), UsageError);
    EXPECT_THROW(format_for("noext"), UsageError);

    const auto dir = test::scratch_dir("draw_files");
    const Sam sam = test::lattice_sam();
    const std::string png = (dir / "x.png").string(), svg = (dir / "x.svg").string();
    draw_sam(lattice_map(), sam, png);
    draw_sam(lattice_map(), sam, svg);
    const auto size = io::image_size(png);
    EXPECT_EQ(size.width, 600);
    EXPECT_EQ(size.height, 500);
    EXPECT_TRUE(well_formed_xml(test::slurp(svg)));
    // No overwrite: the file stays as it was.
    const std::string before = test::slurp(png);
    DrawOptions o;
    o.scale = 0.5;
    EXPECT_THROW(draw_sam(lattice_map(), sam, png, o, false), IoError);
    EXPECT_EQ(test::slurp(png), before);
    // A folder that does not exist: an error, and nothing left behind.
    EXPECT_THROW(draw_sam(lattice_map(), sam, (dir / "no" / "y.png").string()), IoError);
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& f : std::filesystem::directory_iterator(dir)) ++files;
    EXPECT_EQ(files, 2u);
}

TEST(Draw, ReferenceMapsDrawAtTheirSize) {
    const std::filesystem::path ref = test::reference_dir;
    if (!std::filesystem::is_directory(ref)) GTEST_SKIP() << "reference maps not found at " << ref;
    int maps = 0;
    for (const char* sub : {"hand_drawn", "satmap"}) {
        if (!std::filesystem::is_directory(ref / sub)) continue;
        for (const auto& f : std::filesystem::directory_iterator(ref / sub)) {
            const std::string name = f.path().filename().string();
            if (!name.ends_with("_graph.json")) continue;
            const std::string stem = name.substr(0, name.size() - 11);
            auto image = ref / sub / (stem + ".jpeg");
            if (!std::filesystem::exists(image)) image = ref / sub / (stem + ".png");
            const cv::Mat map = io::read_image(image.string());
            io::ReferenceImportOptions opt;
            opt.image_width = map.cols;
            opt.image_height = map.rows;
            const Sam sam = io::read_reference_json(f.path().string(), opt);
            const cv::Mat img = render_raster(sam_scene(map, sam));
            EXPECT_EQ(img.size(), map.size()) << name;
            const auto ev = eval::evaluate(sam, sam);
            EXPECT_TRUE(map_with_margin(render_raster(diff_scene(map, sam, sam, ev)).size(), map.size())) << name;
            ++maps;
        }
    }
    EXPECT_GE(maps, 1);
}

// A small map: the legend would cover most of it, so it goes into a margin beside the map,
// which is drawn exactly as without a legend.
TEST(DrawLegend, SmallMapPutsTheLegendInAMargin) {
    const cv::Mat map(150, 200, CV_8UC3, cv::Scalar(200, 200, 200));
    Sam sam;
    const auto a = sam.add_node(NodeKind::changepoint, 30, 30), b = sam.add_node(NodeKind::changepoint, 170, 30);
    const auto c = sam.add_node(NodeKind::destination, 170, 120);
    sam.add_edge(a, b, EdgeProps{"e0", 1, 0, std::nullopt, std::nullopt, {}});
    sam.add_edge(b, c, EdgeProps{"e1", 2, 0, std::nullopt, std::nullopt, {}});
    DrawOptions o;
    o.title = "small.graphml";
    const Scene sc = sam_scene(map, sam, o);
    EXPECT_TRUE(sc.width > 200 || sc.height > 150) << sc.width << " x " << sc.height;
    int legend_boxes = 0;
    for (const auto& shape : sc.shapes)
        if (const auto* r = std::get_if<Rect>(&shape)) {
            ++legend_boxes;
            EXPECT_TRUE(r->x >= 200 || r->y >= 150) << "legend box at " << r->x << ", " << r->y << " covers the map";
        }
    EXPECT_EQ(legend_boxes, 1);
    o.legend = false;
    const cv::Mat bare = render_raster(sam_scene(map, sam, o));
    ASSERT_EQ(bare.size(), map.size());
    const cv::Mat with = render_raster(sc);
    cv::Mat diff;
    cv::absdiff(with(cv::Rect(0, 0, 200, 150)), bare, diff);
    EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0) << "the map part changed";
    // The diff legend (wider) too; deterministic.
    const auto ev = eval::evaluate(sam, sam);
    const Scene d1 = diff_scene(map, sam, sam, ev), d2 = diff_scene(map, sam, sam, ev);
    EXPECT_TRUE(d1.width > 200 || d1.height > 150);
    EXPECT_EQ(encode_scene(d1, Format::png), encode_scene(d2, Format::png));
    // A large map keeps its size: the legend fits over it.
    EXPECT_EQ(render_raster(sam_scene(lattice_map(), test::lattice_sam())).size(), lattice_map().size());
}

// Node ids on a crowded graph: no label overlaps another label or any node marker.
TEST(DrawLabels, DoNotOverlapOnACrowdedGraph) {
    const cv::Mat map(200, 400, CV_8UC3, cv::Scalar(255, 255, 255));
    Sam sam;
    std::vector<NodeId> row;
    for (int i = 0; i < 14; ++i) row.push_back(sam.add_node(NodeKind::changepoint, 60 + 14 * i, 60, "n" + std::to_string(10 + i)));
    for (int i = 0; i < 6; ++i) sam.add_node(NodeKind::destination, 80 + 30 * i, 100 + 6 * (i % 2), "dst" + std::to_string(i));
    for (std::size_t i = 0; i + 1 < row.size(); ++i)
        sam.add_edge(row[i], row[i + 1], EdgeProps{"e" + std::to_string(i), 1, 0, std::nullopt, std::nullopt, {}});
    DrawOptions o;
    o.labels = true;
    o.legend = false;
    for (int pass = 0; pass < 2; ++pass) {
        SCOPED_TRACE(pass ? "diff" : "plain");
        const Scene sc = pass ? diff_scene(map, sam, sam, eval::evaluate(sam, sam), o) : sam_scene(map, sam, o);
        struct B {
            double x0, y0, x1, y1;
        };
        std::vector<B> labels, markers;
        std::vector<std::string> texts;
        for (const auto& shape : sc.shapes) {
            if (const auto* t = std::get_if<Text>(&shape)) {
                labels.push_back({t->pos.x, t->pos.y - t->size, t->pos.x + text_width(t->text, t->size), t->pos.y + 0.25 * t->size});
                texts.push_back(t->text);
            } else if (const auto* c = std::get_if<Circle>(&shape)) {
                markers.push_back({c->centre.x - c->radius, c->centre.y - c->radius, c->centre.x + c->radius, c->centre.y + c->radius});
            } else if (const auto* p = std::get_if<Polygon>(&shape); p && p->points.size() == 4) {  // destination diamonds
                B b{1e9, 1e9, -1e9, -1e9};
                for (const auto& q : p->points) b = {std::min(b.x0, q.x), std::min(b.y0, q.y), std::max(b.x1, q.x), std::max(b.y1, q.y)};
                markers.push_back(b);
            }
        }
        ASSERT_EQ(labels.size(), sam.num_nodes());
        auto overlap = [](const B& a, const B& b) { return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1; };
        for (std::size_t i = 0; i < labels.size(); ++i) {
            EXPECT_GE(labels[i].x0, 0) << texts[i];
            EXPECT_GE(labels[i].y0, 0) << texts[i];
            for (std::size_t j = i + 1; j < labels.size(); ++j) EXPECT_FALSE(overlap(labels[i], labels[j])) << texts[i] << " / " << texts[j];
            for (const auto& m : markers) EXPECT_FALSE(overlap(labels[i], m)) << texts[i] << " over a node";
        }
    }
}

TEST(DrawDiff, TitleSaysWhichIsThePrediction) {
    EXPECT_EQ(diff_title("run/pred.graphml", "gt/truth.graphml"), "prediction: pred.graphml  truth: truth.graphml");
    EXPECT_EQ(diff_title("a/x.graphml", "b/x.graphml"), "prediction: a/x.graphml  truth: b/x.graphml");
    EXPECT_EQ(diff_title("out/a/x.graphml", "ref/a/x.graphml"), "prediction: out/a/x.graphml  truth: ref/a/x.graphml");
    EXPECT_EQ(diff_title("-", "b/x.graphml"), "prediction: <stdin>  truth: x.graphml");
    EXPECT_EQ(diff_title("x.graphml", "./x.graphml"), "prediction: x.graphml  truth: x.graphml");  // the same file
    DrawOptions o;
    o.title = diff_title("a/x.graphml", "b/x.graphml");
    const Sam sam = test::lattice_sam();
    const std::string svg = render_svg(diff_scene(lattice_map(), sam, sam, eval::evaluate(sam, sam), o));
    EXPECT_NE(svg.find(">prediction: a/x.graphml  truth: b/x.graphml<"), std::string::npos);
}

}  // namespace
}  // namespace sam::draw
