// Tests of phi_road (sam::roads): the network's shape contract, the training target, model
// files, that training on generated satellite maps learns their roads, and the whole read
// through a road mask (library and `sam-read --road-model`).
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iostream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sam/graph/ops.hpp"
#include "sam/graph/validate.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/map_list.hpp"
#include "sam/roads/road_model.hpp"
#include "sam/roads/road_train.hpp"
#include "sam/synth/dataset.hpp"
#include "sam_test_paths.hpp"

namespace fs = std::filesystem;
using namespace sam;

namespace {

fs::path temp_dir(const std::string& name) {
    const fs::path d = fs::path(sam::test::binary_dir) / "tests" / "roads" / "tmp" / (name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// A model folder for SAM_MODEL_DIR: links to the bundled models except those named, which the
// test writes itself.
void link_models_except(const fs::path& bundled, const fs::path& dir, std::initializer_list<const char*> except) {
    fs::create_directories(dir);
    for (const auto& f : fs::directory_iterator(bundled)) {
        if (!f.is_regular_file()) continue;
        const std::string name = f.path().filename().string();
        if (std::none_of(except.begin(), except.end(), [&](const char* e) { return name == e; }))
            fs::create_symlink(f.path(), dir / name);
    }
}

io::AnnotatedMap generated(std::uint64_t seed) {
    auto g = synth::generate_map(synth::MapType::satellite, seed);
    io::AnnotatedMap m;
    m.name = "seed" + std::to_string(seed);
    m.image = g.rendering.image;
    m.sam = g.rendering.gt.sam;
    return m;
}

// A model trained briefly on two generated satellite maps (training seeds), shared by the tests.
roads::RoadModel& trained() {
    static roads::RoadModel model = [] {
        roads::RoadTrainOptions o;
        o.steps = 250;
        o.batch = 4;
        o.crop = 64;
        o.params.input_scale = 0.5;
        o.seed = 3;
        return roads::train_road_model({generated(1), generated(2)}, o);
    }();
    return model;
}

int run(const std::string& cmd, std::string* err = nullptr) {
    const std::string errfile = (fs::temp_directory_path() / ("roads_test_err_" + std::to_string(::getpid()))).string();
    const int status = std::system((cmd + " 2> '" + errfile + "'").c_str());
    if (err) {
        std::ifstream in(errfile);
        std::stringstream ss;
        ss << in.rdbuf();
        *err = ss.str();
    }
    fs::remove(errfile);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST(RoadNet, OutputHasTheInputSizeAndSizesMustBeMultiples) {
    roads::RoadNet net;
    net->eval();
    torch::NoGradGuard g;
    EXPECT_EQ(net->forward(torch::zeros({2, 3, 64, 80})).sizes(), (std::vector<int64_t>{2, 1, 64, 80}));
    EXPECT_THROW(net->forward(torch::zeros({1, 3, 60, 64})), std::invalid_argument);
    EXPECT_THROW(roads::RoadNetOptions::from_json({{"type", "road_unet"}, {"channels", {16}}}), std::invalid_argument);
}

TEST(RoadTarget, RoadNearEdgesUnscoredBandThenBackground) {
    Sam sam;
    NodeProps a, b;
    a.x = 10, a.y = 20, b.x = 90, b.y = 20;
    const auto u = sam.add_node(a), v = sam.add_node(b);
    EdgeProps e;
    sam.add_edge(u, v, e);
    const cv::Mat t = roads::road_target(sam, cv::Size(100, 50), 3, 6);
    EXPECT_EQ(t.at<float>(20, 50), 1.0f);
    EXPECT_EQ(t.at<float>(23, 50), 1.0f);
    EXPECT_EQ(t.at<float>(25, 50), 0.5f);
    EXPECT_EQ(t.at<float>(30, 50), 0.0f);
}

// A T junction cluster centred at (100, 100) with arms 20 px out to the west, east and
// south (joined by turns, go-forward across), each arm joined by go-forward to an end 60 px
// farther out; every edge both ways, as the ground truth stores them.
Sam t_cluster() {
    Sam sam(BehaviourSet::decision());
    const int L = 0, F = 1, R = 2;
    auto node = [&](NodeKind k, double x, double y) {
        NodeProps p;
        p.kind = k, p.x = x, p.y = y;
        return sam.add_node(p);
    };
    const auto w = node(NodeKind::changepoint, 80, 100), e = node(NodeKind::changepoint, 120, 100),
               s = node(NodeKind::changepoint, 100, 120);
    const auto we = node(NodeKind::destination, 20, 100), ee = node(NodeKind::destination, 180, 100),
               se = node(NodeKind::destination, 100, 180);
    auto both = [&](NodeId a, NodeId b, int ab, int ba) {
        sam.add_edge(a, b, ab, 0);
        sam.add_edge(b, a, ba, 0);
    };
    both(w, e, F, F);
    both(s, w, R, L);  // from the south arm (heading north) west is a left turn: edge s->w is left
    both(s, e, L, R);
    both(w, we, F, F);
    both(e, ee, F, F);
    both(s, se, F, F);
    return sam;
}

TEST(RoadTarget, CentreLinesCollapseClustersToTheirCentre) {
    const Sam sam = t_cluster();
    const auto segs = roads::centre_line_segments(sam);
    ASSERT_EQ(segs.size(), 3u);  // centre to each end, once per pair
    for (const auto& [a, b] : segs) {
        const cv::Point2d c = std::hypot(a.x - 100, a.y - 100) < std::hypot(b.x - 100, b.y - 100) ? a : b;
        EXPECT_NEAR(c.x, 100.0, 0.5);
        EXPECT_NEAR(c.y, 100.0, 0.5);  // not the arms' mean (100, 106.7)
    }
    const cv::Mat edges = roads::road_target(sam, cv::Size(200, 200), 2, 4);
    const cv::Mat centre = roads::road_target(sam, cv::Size(200, 200), 2, 4, true);
    // The turn edge from the west arm to the south arm passes (90, 110): road in the SAM's
    // own edges, background in the centre lines; the junction centre is road in both only
    // in the centre lines (the edges pass 0 px from it along w-e too: check the stem).
    EXPECT_EQ(edges.at<float>(110, 90), 1.0f);
    EXPECT_EQ(centre.at<float>(110, 90), 0.0f);
    EXPECT_EQ(centre.at<float>(110, 100), 1.0f);  // the stem south from the centre
    EXPECT_EQ(centre.at<float>(100, 100), 1.0f);
    EXPECT_EQ(centre.at<float>(100, 60), 1.0f);
}

void file_round_trip(roads::RoadModel& m) {
    SCOPED_TRACE("file round trip");
    const fs::path d = temp_dir("roundtrip");
    m.save((d / "road.pt").string());
    roads::RoadModel back = roads::RoadModel::load((d / "road.pt").string());
    const cv::Mat img = generated(100000).image;
    const cv::Mat p1 = roads::road_probability(img, m), p2 = roads::road_probability(img, back);
    ASSERT_EQ(p1.size(), img.size());
    EXPECT_EQ(cv::norm(p1, p2, cv::NORM_INF), 0.0);
    EXPECT_EQ(back.params.input_scale, 0.5);
    EXPECT_TRUE(back.card.contains("training"));
}

// A map above RoadTiling::whole_max_pixels is scored in tiles with a margin of context: the same
// probability as one pass, to float rounding; without the margin the tile edges show.
void tiled_like_whole(roads::RoadModel& m) {
    SCOPED_TRACE("tiled probability");
    const cv::Mat img = generated(100000).image;
    const cv::Mat whole = roads::road_probability(img, m);
    const cv::Mat tiled = roads::road_probability(img, m, roads::RoadTiling{0, 64, 64});
    ASSERT_EQ(tiled.size(), whole.size());
    const double diff = cv::norm(whole, tiled, cv::NORM_INF);
    std::cerr << "tiles of 64 px with 64 px of context: largest difference " << diff << "\n";
    EXPECT_LT(diff, 1e-3);
    const double bare = cv::norm(whole, roads::road_probability(img, m, roads::RoadTiling{0, 64, 0}), cv::NORM_INF);
    std::cerr << "... without context: " << bare << "\n";
    EXPECT_GT(bare, 10 * std::max(diff, 1e-4));
}

TEST(RoadRead, FreeSpaceRisesAboveAPlateauOfMidGrey) {
    // An occupancy grid: 60% unknown at 205, 35% free at 254, walls at 0.
    cv::Mat grid(100, 100, CV_8UC1, cv::Scalar(205));
    grid(cv::Rect(0, 0, 100, 35)).setTo(254);
    grid.row(35).setTo(0);
    int plateau = 0;
    EXPECT_EQ(roads::free_space_threshold(grid, 128, &plateau), 207);
    EXPECT_EQ(plateau, 205);
    // A plan on white paper, black walls and grey below the card's threshold: as the card says.
    cv::Mat plan(100, 100, CV_8UC1, cv::Scalar(250));
    plan(cv::Rect(0, 0, 100, 20)).setTo(100);
    plan(cv::Rect(0, 20, 100, 5)).setTo(0);
    EXPECT_EQ(roads::free_space_threshold(plan, 128, &plateau), 128);
    EXPECT_EQ(plateau, -1);
    // Paper that is itself grey (238) with nothing brighter is the free space, not a plateau.
    cv::Mat paper(100, 100, CV_8UC1, cv::Scalar(238));
    paper.row(50).setTo(20);
    EXPECT_EQ(roads::free_space_threshold(paper, 128), 128);
    // A small grey patch (5%, a shaded room) does not count.
    cv::Mat patch(100, 100, CV_8UC1, cv::Scalar(255));
    patch(cv::Rect(0, 0, 50, 10)).setTo(180);
    EXPECT_EQ(roads::free_space_threshold(patch, 128), 128);
    // Two plateaus: the brighter one (here grey walls at 211 over an outside at 180) decides.
    cv::Mat two(100, 100, CV_8UC1, cv::Scalar(255));
    two(cv::Rect(0, 0, 100, 30)).setTo(180);
    two(cv::Rect(0, 30, 100, 12)).setTo(211);
    EXPECT_EQ(roads::free_space_threshold(two, 128, &plateau), 213);
    EXPECT_EQ(plateau, 211);
}

TEST(RoadTrain, DeterministicForASeed) {
    roads::RoadTrainOptions o;
    o.steps = 5;
    o.batch = 2;
    o.crop = 32;
    const auto maps = std::vector<io::AnnotatedMap>{generated(1)};
    auto a = roads::train_road_model(maps, o), b = roads::train_road_model(maps, o);
    const cv::Mat img = generated(2).image;
    EXPECT_EQ(cv::norm(roads::road_probability(img, a), roads::road_probability(img, b), cv::NORM_INF), 0.0);
}

void whole_read(roads::RoadModel& m) {
    SCOPED_TRACE("whole read");
    const auto map = generated(100001);
    roads::RoadReadOptions o;
    for (auto v : map.sam.nodes())
        if (map.sam.node(v).kind == NodeKind::destination) o.destinations.emplace_back(map.sam.node(v).x, map.sam.node(v).y);
    ASSERT_FALSE(o.destinations.empty());
    const auto r = roads::read_with_roads(map.image, m, o);
    EXPECT_TRUE(validate(r.sam).valid()) << validate(r.sam).to_text();
    EXPECT_EQ(r.mask.size(), map.image.size());
    EXPECT_GT(r.stats.destinations_at_ends + r.stats.destinations_on_roads, 0u);
    for (auto v : r.sam.nodes())
        if (r.sam.node(v).kind == NodeKind::destination) {
            double best = 1e9;
            for (const auto& d : o.destinations) best = std::min(best, std::hypot(r.sam.node(v).x - d.x, r.sam.node(v).y - d.y));
            EXPECT_LT(best, 1.0) << "every destination of the read is one given";
        }
}

// sam-read --road-model reads a map, and refuses what it cannot do.
void cli(roads::RoadModel& m) {
    SCOPED_TRACE("sam-read --road-model");
    const fs::path d = temp_dir("cli");
    m.save((d / "road.pt").string());
    const auto map = generated(100001);
    cv::imwrite((d / "map.png").string(), map.image);
    io::write_graphml(map.sam, (d / "gt.graphml").string());
    const std::string read = std::string(sam::test::tools_dir) + "/sam-read/sam-read";
    std::string err;
    ASSERT_EQ(run(read + " --road-model '" + (d / "road.pt").string() + "' '" + (d / "map.png").string() +
                      "' --destinations '" + (d / "gt.graphml").string() + "' -o '" + (d / "out.graphml").string() +
                      "' --road-mask '" + (d / "mask.png").string() + "'",
                  &err),
              0)
        << err;
    const Sam sam = io::read_graphml((d / "out.graphml").string());
    EXPECT_TRUE(validate(sam).valid());
    EXPECT_EQ(sam.props().map_type, "satellite");
    EXPECT_EQ(cv::imread((d / "mask.png").string(), cv::IMREAD_UNCHANGED).size(), map.image.size());
    EXPECT_EQ(run(read + " --road-model '" + (d / "road.pt").string() + "' --stage nodes '" + (d / "map.png").string() + "'", &err), 2);
    EXPECT_NE(err.find("--road-model"), std::string::npos) << err;
    EXPECT_EQ(run(read + " --type satellite --road-model none --road-mask x.png '" + (d / "map.png").string() + "'", &err), 2);
    EXPECT_NE(err.find("--road-mask needs --road-model"), std::string::npos) << err;
    // --type satellite reads through the bundled road model, --road-model none through the
    // networks: on a real satellite crop (the bundled model was trained on real images; it finds
    // no road on the generated maps' rendering).
    const fs::path ref = fs::path(sam::test::reference_dir) / "satmap";
    if (!fs::exists(ref / "TuasSouth3.png") || !fs::exists(ref / "TuasSouth3_graph.json")) {
        std::cerr << "skipped the bundled road model's read: no reference satellite maps in " << ref << "\n";
        return;
    }
    const std::string tool_dir = sam::test::tools_dir;
    ASSERT_EQ(run(tool_dir + "/sam-annotate/sam-annotate -q import --type satellite '" + (ref / "TuasSouth3_graph.json").string() +
                      "' -o '" + (d / "ts3.graphml").string() + "'", &err), 0) << err;
    const std::string ts3 = " --type satellite '" + (ref / "TuasSouth3.png").string() + "' --destinations '" +
                            (d / "ts3.graphml").string() + "'";
    ASSERT_EQ(run(read + " -v" + ts3 + " -o '" + (d / "bundled.graphml").string() + "'", &err), 0) << err;
    EXPECT_NE(err.find("satellite_road.pt"), std::string::npos) << err;
    const Sam bundled = io::read_graphml((d / "bundled.graphml").string());
    EXPECT_TRUE(validate(bundled).valid());
    EXPECT_NE(bundled.props().provenance.parameters.find("road_model"), std::string::npos);
    ASSERT_EQ(run(read + " --road-model none" + ts3 + " -o '" + (d / "networks.graphml").string() + "'", &err), 0) << err;
    EXPECT_EQ(io::read_graphml((d / "networks.graphml").string()).props().provenance.parameters.find("road_model"),
              std::string::npos);
    EXPECT_EQ(run(read + " --road-model '" + (d / "map.png").string() + "' '" + (d / "map.png").string() + "' -o '" +
                      (d / "bad.graphml").string() + "'",
                  &err),
              1);
    EXPECT_NE(err.find("map.png"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(d / "bad.graphml"));
}

// One test case for everything that needs a trained model: ctest runs each case in a process
// of its own, and the training is the slow part (about 25 s).
TEST(RoadModel, TrainedOnGeneratedMaps) {
    roads::RoadModel& m = trained();
    // 250 short steps on two maps find the roads of a map it never saw: pixel F1 0.63 against
    // 0 untrained (measured 2026-12-19, at the default threshold 0.5: the untrained net says no road).
    {
        const auto map = generated(100000);
        const auto v = roads::validate_road_model(m, {map}, false);
        roads::RoadModel untrained;
        untrained.net = roads::RoadNet(roads::RoadNetOptions{});
        untrained.net->eval();
        untrained.params = m.params;
        const auto v0 = roads::validate_road_model(untrained, {map}, false);
        std::cerr << "pixel F1 trained " << v.f1 << " untrained " << v0.f1 << "\n";
        EXPECT_GT(v.f1, 0.5) << "precision " << v.precision << " recall " << v.recall;
        EXPECT_GT(v.f1, v0.f1 + 0.2);
    }
    file_round_trip(m);
    tiled_like_whole(m);
    whole_read(m);
    cli(m);
}


// The default sketch read keeps the road read unless it reads no road, or is more pieces than
// the model's card keeps (keep_pieces: the bundled half-resolution model keeps any number, as
// measured in eval/README.md; session 13's model kept one). A wall painted across test sketch
// 200000 cuts its road read in two; the provenance says which read was kept, and why. A road
// model the user names is kept as it reads.
TEST(RoadRead, SketchRoadReadKeptUnlessMorePiecesThanTheCardKeeps) {
    const fs::path d = temp_dir("sketch_fallback");
    auto g = synth::generate_map(synth::MapType::sketch, 200000);
    cv::Mat cut = g.rendering.image.clone();
    if (cut.channels() == 1) cv::cvtColor(cut, cut, cv::COLOR_GRAY2BGR);
    cv::rectangle(cut, cv::Point(cut.cols / 2 - 6, 0), cv::Point(cut.cols / 2 + 6, cut.rows - 1), cv::Scalar::all(0), cv::FILLED);
    cv::imwrite((d / "map.png").string(), g.rendering.image);
    cv::imwrite((d / "cut.png").string(), cut);
    io::write_graphml(g.rendering.gt.sam, (d / "gt.graphml").string());
    const std::string read = std::string(sam::test::tools_dir) + "/sam-read/sam-read --type sketch --destinations '" +
                             (d / "gt.graphml").string() + "' ";
    auto params = [&](const std::string& name) {
        return nlohmann::json::parse(io::read_graphml((d / name).string()).props().provenance.parameters);
    };
    const fs::path bundled = fs::path(sam::test::source_dir) / "models";
    ASSERT_EQ(roads::RoadModel::load((bundled / "sketch_road.pt").string()).params.keep_pieces, 0);
    std::string err;
    ASSERT_EQ(run(read + "-v '" + (d / "map.png").string() + "' -o '" + (d / "kept.graphml").string() + "'", &err), 0) << err;
    EXPECT_NE(err.find("sketch_road.pt"), std::string::npos) << err;
    EXPECT_EQ(params("kept.graphml")["road_model"]["file"], "sketch_road.pt");
    EXPECT_FALSE(params("kept.graphml").contains("road_read"));
    EXPECT_EQ(sam::pieces(io::read_graphml((d / "kept.graphml").string())).count, 1u);
    // The bundled card keeps the cut map's two pieces.
    ASSERT_EQ(run(read + "'" + (d / "cut.png").string() + "' -o '" + (d / "pieces.graphml").string() + "'", &err), 0) << err;
    EXPECT_FALSE(params("pieces.graphml").contains("road_read"));
    EXPECT_GT(sam::pieces(io::read_graphml((d / "pieces.graphml").string())).count, 1u);

    // A model dir whose sketch road model keeps one piece: the cut map falls back to the networks.
    const fs::path dir = d / "models";
    link_models_except(bundled, dir, {"sketch_road.pt"});
    auto one = roads::RoadModel::load((bundled / "sketch_road.pt").string());
    one.params.keep_pieces = 1;
    one.save((dir / "sketch_road.pt").string());
    const std::string read_one = "SAM_MODEL_DIR='" + dir.string() + "' " + read;
    ASSERT_EQ(run(read_one + "-v '" + (d / "cut.png").string() + "' -o '" + (d / "fallback.graphml").string() + "'", &err), 0) << err;
    EXPECT_NE(err.find("read with the node and edge networks instead"), std::string::npos) << err;
    EXPECT_EQ(err.find("warning:"), std::string::npos) << "the rejected road read's warnings are not the read's: " << err;
    const auto fallback = params("fallback.graphml");
    EXPECT_FALSE(fallback.contains("road_model"));
    ASSERT_TRUE(fallback.contains("road_read")) << fallback.dump();
    EXPECT_EQ(fallback["road_read"]["kept"], false);
    EXPECT_NE(fallback["road_read"]["why"].get<std::string>().find("keeps 1 piece at most"), std::string::npos) << fallback.dump();
    const Sam networks = io::read_graphml((d / "fallback.graphml").string());
    EXPECT_GT(networks.num_edges(), 0u);  // (a destination the wall cuts off stays without an edge)
    EXPECT_EQ(networks.props().provenance.model, "sketch_node.pt");
    // The same as --road-model none, but for the provenance's road_read.
    ASSERT_EQ(run(read + "--road-model none '" + (d / "cut.png").string() + "' -o '" + (d / "none.graphml").string() + "'", &err), 0)
        << err;
    EXPECT_FALSE(params("none.graphml").contains("road_read"));
    EXPECT_EQ(io::read_graphml((d / "none.graphml").string()).num_edges(), networks.num_edges());
    // A road model the user names is kept as it reads.
    ASSERT_EQ(run(read_one + "--road-model '" + (dir / "sketch_road.pt").string() + "' '" + (d / "cut.png").string() + "' -o '" +
                      (d / "named.graphml").string() + "'",
                  &err),
              0)
        << err;
    EXPECT_EQ(params("named.graphml")["road_model"]["file"], "sketch_road.pt");
    EXPECT_GT(sam::pieces(io::read_graphml((d / "named.graphml").string())).count, 1u);
}

// A road model's card may name the model that reads a map its own read does not keep
// (params.fallback, a file beside it): the bundled half-resolution floor-plan model falls back to
// the full-resolution one where its mask holds no corridor the destinations reach (a plan drawn
// small, such as annotations/sal2). A chain ends at a model without a fallback: the error, for a
// floor-plan. The provenance says which read was not kept, and why.
TEST(RoadRead, FloorplanRoadReadFallsBackToTheModelItsCardNames) {
    roads::RoadModelParams p;
    p.fallback = "floorplan_road_full.pt";
    EXPECT_EQ(roads::RoadModelParams::from_json(p.to_json()).fallback, "floorplan_road_full.pt");
    EXPECT_FALSE(roads::RoadModelParams().to_json().contains("fallback"));
    for (const char* bad : {"../floorplan_road.pt", "models/floorplan_road.pt", "floorplan_road.onnx", ".pt", ".."}) {
        auto j = p.to_json();
        j["fallback"] = bad;
        EXPECT_THROW(roads::RoadModelParams::from_json(j), std::invalid_argument) << bad;
    }
    const fs::path bundled = fs::path(sam::test::source_dir) / "models";
    const auto half = roads::RoadModel::load((bundled / "floorplan_road.pt").string());
    ASSERT_EQ(half.params.fallback, "floorplan_road_full.pt");
    EXPECT_EQ(half.params.input_scale, 0.5);
    const auto full = roads::RoadModel::load((bundled / "floorplan_road_full.pt").string());
    EXPECT_TRUE(full.params.fallback.empty());
    EXPECT_EQ(full.params.input_scale, 1.0);

    const fs::path d = temp_dir("floorplan_fallback");
    auto g = synth::generate_map(synth::MapType::floorplan, 200000);
    cv::imwrite((d / "map.png").string(), g.rendering.image);
    io::write_graphml(g.rendering.gt.sam, (d / "gt.graphml").string());
    // A model folder whose models read no road at all (threshold 1: no probability is above it).
    auto folder = [&](const std::string& name, const std::string& fallback, bool full_reads) {
        const fs::path dir = d / name;
        link_models_except(bundled, dir, {"floorplan_road.pt", "floorplan_road_full.pt"});
        auto blind = half;
        blind.params.threshold = 1.0;
        blind.params.fallback = fallback;
        blind.save((dir / "floorplan_road.pt").string());
        if (full_reads) {
            fs::create_symlink(bundled / "floorplan_road_full.pt", dir / "floorplan_road_full.pt");
        } else {
            auto blind_full = full;
            blind_full.params.threshold = 1.0;
            blind_full.save((dir / "floorplan_road_full.pt").string());
        }
        return "SAM_MODEL_DIR='" + dir.string() + "' " + std::string(sam::test::tools_dir) +
               "/sam-read/sam-read --type floorplan --destinations '" + (d / "gt.graphml").string() + "' '" +
               (d / "map.png").string() + "' -o ";
    };
    auto params = [&](const std::string& name) {
        return nlohmann::json::parse(io::read_graphml((d / name).string()).props().provenance.parameters);
    };
    std::string err;
    ASSERT_EQ(run(folder("falls_back", "floorplan_road_full.pt", true) + "'" + (d / "fallback.graphml").string() + "' -v", &err), 0)
        << err;
    EXPECT_NE(err.find("read with floorplan_road_full.pt instead"), std::string::npos) << err;
    const auto fb = params("fallback.graphml");
    EXPECT_EQ(fb["road_model"]["file"], "floorplan_road_full.pt") << fb.dump();
    ASSERT_TRUE(fb.contains("road_read")) << fb.dump();
    EXPECT_EQ(fb["road_read"]["model"], "floorplan_road.pt");
    EXPECT_EQ(fb["road_read"]["kept"], false);
    EXPECT_NE(fb["road_read"]["why"].get<std::string>().find("no road in the mask"), std::string::npos) << fb.dump();
    const Sam fallback = io::read_graphml((d / "fallback.graphml").string());
    EXPECT_EQ(fallback.props().provenance.model, "floorplan_road_full.pt");
    // Destinations from stdin reach the fallback's read too ('-' is read once, not per read).
    ASSERT_EQ(run("SAM_MODEL_DIR='" + (d / "falls_back").string() + "' " + std::string(sam::test::tools_dir) +
                      "/sam-read/sam-read --type floorplan --destinations - '" + (d / "map.png").string() + "' -o '" +
                      (d / "stdin.graphml").string() + "' < '" + (d / "gt.graphml").string() + "'",
                  &err),
              0)
        << err;
    const Sam from_stdin = io::read_graphml((d / "stdin.graphml").string());
    EXPECT_EQ(from_stdin.num_nodes(), fallback.num_nodes());
    EXPECT_EQ(from_stdin.num_edges(), fallback.num_edges());
    // The same read as naming the full-resolution model.
    ASSERT_EQ(run(std::string(sam::test::tools_dir) + "/sam-read/sam-read --type floorplan --destinations '" +
                      (d / "gt.graphml").string() + "' --road-model '" + (bundled / "floorplan_road_full.pt").string() + "' '" +
                      (d / "map.png").string() + "' -o '" + (d / "named.graphml").string() + "'",
                  &err),
              0)
        << err;
    const Sam named = io::read_graphml((d / "named.graphml").string());
    EXPECT_GT(named.num_edges(), 0u);
    EXPECT_EQ(fallback.num_nodes(), named.num_nodes());
    EXPECT_EQ(fallback.num_edges(), named.num_edges());

    // The chain ends at a model without a fallback: that read's error, and no output.
    EXPECT_EQ(run(folder("both_blind", "floorplan_road_full.pt", false) + "'" + (d / "none.graphml").string() + "'", &err), 1)
        << err;
    EXPECT_NE(err.find("map.png"), std::string::npos) << err;
    EXPECT_NE(err.find("no road in the mask"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(d / "none.graphml"));
    // A card that names itself ends too; one that names a missing file says which.
    EXPECT_EQ(run(folder("loop", "floorplan_road.pt", true) + "'" + (d / "loop.graphml").string() + "'", &err), 1) << err;
    EXPECT_NE(err.find("no road in the mask"), std::string::npos) << err;
    EXPECT_EQ(run(folder("missing", "floorplan_road_gone.pt", true) + "'" + (d / "missing.graphml").string() + "'", &err), 1)
        << err;
    EXPECT_NE(err.find("floorplan_road_gone.pt"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(d / "missing.graphml"));
}

// A sketch's chain of fallbacks ends at the node and edge networks; the provenance lists every
// road read not kept, in order.
TEST(RoadRead, ASketchChainEndsAtTheNetworksAndRecordsEveryReadNotKept) {
    const fs::path d = temp_dir("sketch_chain");
    auto g = synth::generate_map(synth::MapType::sketch, 200000);
    cv::imwrite((d / "map.png").string(), g.rendering.image);
    io::write_graphml(g.rendering.gt.sam, (d / "gt.graphml").string());
    const fs::path bundled = fs::path(sam::test::source_dir) / "models";
    const fs::path dir = d / "models";
    link_models_except(bundled, dir, {"sketch_road.pt"});
    auto blind = roads::RoadModel::load((bundled / "sketch_road.pt").string());
    blind.params.threshold = 1.0;  // reads no road
    blind.save((dir / "sketch_road_b.pt").string());
    blind.params.fallback = "sketch_road_b.pt";
    blind.save((dir / "sketch_road.pt").string());
    std::string err;
    ASSERT_EQ(run("SAM_MODEL_DIR='" + dir.string() + "' " + std::string(sam::test::tools_dir) +
                      "/sam-read/sam-read -v --type sketch --destinations '" + (d / "gt.graphml").string() + "' '" +
                      (d / "map.png").string() + "' -o '" + (d / "read.graphml").string() + "'",
                  &err),
              0)
        << err;
    EXPECT_NE(err.find("read with sketch_road_b.pt instead"), std::string::npos) << err;
    EXPECT_NE(err.find("read with the node and edge networks instead"), std::string::npos) << err;
    const Sam read = io::read_graphml((d / "read.graphml").string());
    EXPECT_EQ(read.props().provenance.model, "sketch_node.pt");
    EXPECT_GT(read.num_edges(), 0u);
    const auto params = nlohmann::json::parse(read.props().provenance.parameters);
    ASSERT_TRUE(params.contains("road_read") && params["road_read"].is_array()) << params.dump();
    ASSERT_EQ(params["road_read"].size(), 2u);
    EXPECT_EQ(params["road_read"][0]["model"], "sketch_road.pt");
    EXPECT_EQ(params["road_read"][1]["model"], "sketch_road_b.pt");
    for (const auto& r : params["road_read"]) EXPECT_EQ(r["kept"], false);
    EXPECT_FALSE(params.contains("road_model"));
}
