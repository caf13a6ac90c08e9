// Training pieces and a tiny end-to-end train-and-predict run on a constructed T junction.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "sam/edges/assemble.hpp"
#include "sam/edges/phi_edge.hpp"
#include "sam/edges/train.hpp"
#include "sam/eval/evaluate.hpp"
#include "sam/io/graphml.hpp"
#include "sam/io/image.hpp"
#include "sam/nn/model_file.hpp"
#include "sam/nn/runtime.hpp"
#include "sam_test_paths.hpp"

using namespace sam;
using namespace sam::edges;

namespace {
constexpr int L = 0, F = 1, R = 2;

// A T junction: a corridor west-east with a branch south, drawn black on white; arm nodes
// W, E, S just before the junction, destinations at the corridor ends.
EdgeTrainMap t_junction() {
    EdgeTrainMap m;
    m.name = "t";
    m.image = cv::Mat(200, 200, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::line(m.image, {20, 100}, {180, 100}, cv::Scalar(0, 0, 0), 3);
    cv::line(m.image, {100, 100}, {100, 180}, cv::Scalar(0, 0, 0), 3);
    auto& g = m.gt;
    auto w = g.add_node(NodeKind::changepoint, 85, 100), e = g.add_node(NodeKind::changepoint, 115, 100);
    auto s = g.add_node(NodeKind::changepoint, 100, 115);
    auto ww = g.add_node(NodeKind::destination, 20, 100), ee = g.add_node(NodeKind::destination, 180, 100);
    auto ss = g.add_node(NodeKind::destination, 100, 180);
    g.add_edge(w, e, F, 0), g.add_edge(w, s, R, 0), g.add_edge(w, ww, F, 1);
    g.add_edge(e, w, F, 0), g.add_edge(e, s, L, 0), g.add_edge(e, ee, F, 1);
    g.add_edge(s, w, L, 0), g.add_edge(s, e, R, 0), g.add_edge(s, ss, F, 1);
    g.add_edge(ww, w, F, 0), g.add_edge(ee, e, F, 0), g.add_edge(ss, s, F, 0);
    return m;
}

PhiEdgeOptions tiny() {
    PhiEdgeOptions o;
    o.crop.window = 240;
    o.crop.input_size = 32;
    o.crop.k = 5;
    o.crop.mark_radius = 1.0;
    o.width_mult = 0.25;
    o.head_hidden = {64, 64};
    o.pool = 2;
    return o;
}
}  // namespace

TEST(EdgeTrain, MirroringSwapsTurnsAndMovesNeighbours) {
    auto m = t_junction();
    const auto nodes = node_points(m.gt);
    const auto out = out_classes(m.gt);
    const auto o = tiny();
    const auto prepared = prepare_map(m.image, o.crop);
    // Node W (0): its neighbours by distance: S (21.2), E (30), WW (65), ...
    auto plain = make_sample(prepared, nodes, out[0], 0, o.crop, m.gt.behaviours(), {});
    CropTransform mt;
    mt.mirror = true;
    auto mir = make_sample(prepared, nodes, out[0], 0, o.crop, m.gt.behaviours(), mt);
    ASSERT_GE(plain.valid, 3);
    EXPECT_EQ(plain.cls[0], class_of(R, 0, 3));  // W -> S turn-right
    EXPECT_EQ(mir.cls[0], class_of(L, 0, 3));    // mirrored: a left turn, same slot
    EXPECT_EQ(plain.cls[1], mir.cls[1]);          // go-forward stays
    EXPECT_EQ(plain.junction, (1 << R) | (1 << F));
    EXPECT_EQ(mir.junction, (1 << L) | (1 << F));
    // S is south-east of W: its disc moves from the right half to the left half.
    const auto s_plain = plain.x[3].nonzero().to(torch::kFloat).mean(0);
    const auto s_mir = mir.x[3].nonzero().to(torch::kFloat).mean(0);
    EXPECT_GT(s_plain[1].item<float>(), 16.0f);
    EXPECT_LT(s_mir[1].item<float>(), 16.0f);
    EXPECT_NEAR(s_plain[0].item<float>(), s_mir[0].item<float>(), 1e-4);
}

TEST(EdgeTrain, SlotInvariantLoss) {
    // A plan that puts neighbour 0 in class (slot 1, F) scores the same for a target saying
    // slot 0 as for one saying slot 1.
    auto s = torch::full({1, 2, 6}, -5.0);
    s[0][0][class_of(F, 1, 3)] = 5.0;
    auto lp = log_sinkhorn(s, torch::tensor(0.0), 50);
    auto valid = torch::tensor({true, true}).reshape({1, 2});
    auto a = slot_invariant_loss(lp, torch::tensor({class_of(F, 0, 3), -1}).reshape({1, 2}), valid, 3, 2);
    auto b = slot_invariant_loss(lp, torch::tensor({class_of(F, 1, 3), -1}).reshape({1, 2}), valid, 3, 2);
    EXPECT_NEAR(a.item<double>(), b.item<double>(), 1e-6);
    auto wrong = slot_invariant_loss(lp, torch::tensor({class_of(L, 0, 3), -1}).reshape({1, 2}), valid, 3, 2);
    EXPECT_GT(wrong.item<double>(), a.item<double>() + 1.0);
}

TEST(EdgeTrain, TinyTrainAndPredictFindsTheJunction) {
    nn::set_threads(1);
    auto m = t_junction();
    EdgeTrainOptions o;
    o.net = tiny();
    o.seed = 5;
    o.supcon_steps = 20;
    o.supcon_batch = 8;
    o.steps = 250;
    o.batch = 16;
    o.lr = 3e-3;
    o.augment.jitter = 2.0;
    EdgeTrainReport rep;
    auto net = train_phi_edge({m}, o, &rep);
    EXPECT_EQ(rep.steps_done, 250);
    EXPECT_LT(rep.loss, 1.0);
    // Store and reload through the model-file format, then predict on the annotated nodes.
    EdgeModel model(std::vector<PhiEdge>{net});
    nlohmann::json card = {{"model_type", "edge"}, {"architecture", edge_architecture({o.net})},
                           {"behaviours", m.gt.behaviours().to_spec()}, {"threshold", 0.5}};
    auto bytes = nn::serialize_model(card, *model);
    auto loaded = load_edge_model_bytes(bytes, "tiny.model");
    Sam pred = m.gt;
    clear_edges(pred);
    auto st = predict_edges(loaded, m.image, pred);
    EXPECT_GT(st.predicted, 0u);
    eval::EvalOptions eo;
    eo.edge_mode = eval::EdgeMode::paper;
    auto ev = eval::evaluate(pred, m.gt, eo);
    EXPECT_GE(ev.counts.edges.recall(), 0.75) << ev.counts.edges.tp << "/" << ev.counts.edges.annotated;
    EXPECT_GE(ev.counts.edges.precision(), 0.75) << ev.counts.edges.tp << "/" << ev.counts.edges.predicted;

    // The same through sam-read --nodes-from (the paper's (B)/(C) protocol), as a pipeline tool.
    namespace fs = std::filesystem;
    const fs::path dir = fs::temp_directory_path() / ("sam_edges_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    nn::write_model_file((dir / "edge.pt").string(), card, *model);
    io::write_image(m.image, (dir / "map.png").string());
    io::write_graphml(m.gt, (dir / "gt.graphml").string());
    const std::string tool = std::string(sam::test::tools_dir) + "/sam-read/sam-read";
    const std::string d = dir.string();
    const int rc = std::system((tool + " -v --nodes-from " + d + "/gt.graphml --edge-model " + d + "/edge.pt " + d +
                                "/map.png > " + d + "/out.graphml 2> " + d + "/err.txt").c_str());
    ASSERT_EQ(WEXITSTATUS(rc), 0);
    {
        // -v ends with whether the read holds together (issue 15): pieces, lone destinations.
        std::ifstream in(d + "/err.txt");
        const std::string log((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        EXPECT_NE(log.find("the SAM: " + std::to_string(m.gt.num_nodes()) + " nodes"), std::string::npos) << log;
        EXPECT_NE(log.find(" piece"), std::string::npos) << log;
        EXPECT_NE(log.find("destinations without an edge"), std::string::npos) << log;
    }
    Sam out = io::read_graphml(d + "/out.graphml");
    EXPECT_EQ(out.num_nodes(), m.gt.num_nodes());
    EXPECT_EQ(out.num_edges(), pred.num_edges());
    for (auto e : out.edges()) {
        EXPECT_TRUE(out.edge(e).score.has_value());
        EXPECT_TRUE(out.edge(e).scale.has_value());
    }
    EXPECT_NE(out.props().provenance.parameters.find("\"edges\""), std::string::npos);
    EXPECT_NE(out.props().provenance.parameters.find("\"nodes_from\""), std::string::npos);
    // A missing edge model is a runtime error; --nodes-from with --stage nodes a usage error.
    EXPECT_EQ(WEXITSTATUS(std::system((tool + " --nodes-from " + d + "/gt.graphml --edge-model " + d + "/none.pt " + d +
                                       "/map.png > /dev/null 2>&1").c_str())), 1);
    EXPECT_EQ(WEXITSTATUS(std::system((tool + " --stage nodes --nodes-from " + d + "/gt.graphml " + d +
                                       "/map.png > /dev/null 2>&1").c_str())), 2);
    // --draw writes an overlay beside the GraphML; a picture format it cannot write is a usage
    // error found before any stage runs, leaving no output behind.
    const std::string base = tool + " --nodes-from " + d + "/gt.graphml --edge-model " + d + "/edge.pt " + d + "/map.png";
    ASSERT_EQ(WEXITSTATUS(std::system((base + " -o " + d + "/drawn.graphml --draw " + d + "/drawn.png 2>/dev/null").c_str())), 0);
    const cv::Mat picture = io::read_image(d + "/drawn.png");
    // The map at its own size; a small map's legend goes into a margin right of it or below.
    EXPECT_GE(picture.cols, m.image.cols);
    EXPECT_GE(picture.rows, m.image.rows);
    EXPECT_TRUE(picture.cols == m.image.cols || picture.rows == m.image.rows);
    EXPECT_EQ(io::read_graphml(d + "/drawn.graphml").num_edges(), out.num_edges());
    EXPECT_EQ(WEXITSTATUS(std::system((base + " -o " + d + "/bad.graphml --draw " + d + "/bad.jpg 2>/dev/null").c_str())), 2);
    EXPECT_FALSE(fs::exists(dir / "bad.graphml"));
    EXPECT_FALSE(fs::exists(dir / "bad.jpg"));
    EXPECT_EQ(WEXITSTATUS(std::system((base + " --draw - > /dev/null 2>&1").c_str())), 2);
    fs::remove_all(dir);
}

TEST(EdgeTrain, SameSeedOnOneThreadGivesIdenticalWeights) {
    nn::set_threads(1);
    const auto m = t_junction();
    EdgeTrainOptions o;
    o.net = tiny();
    o.seed = 11;
    o.supcon_steps = 5;
    o.supcon_batch = 8;
    o.steps = 20;
    o.batch = 8;
    auto bytes_of = [&](const EdgeTrainOptions& opt) {
        EdgeModel model(std::vector<PhiEdge>{train_phi_edge({m}, opt)});
        return nn::serialize_model({{"model_type", "edge"}}, *model);
    };
    const auto first = bytes_of(o);
    EXPECT_EQ(first, bytes_of(o));
    auto other = o;
    other.seed = 12;
    EXPECT_NE(first, bytes_of(other));
}

TEST(EdgeTrain, NodeNoiseKeepsTheCentreAndRemapsItsEdges) {
    // Nodes: 0 changepoint, 1 changepoint (centre), 2 destination, 3 changepoint; the centre's
    // edges go to 0, 2 and 3.
    const std::vector<NodePoint> clean = {{0, 0, false}, {50, 0, false}, {100, 0, true}, {50, 50, false}};
    const std::vector<std::pair<int, int>> clean_out = {{0, 1}, {2, 4}, {3, 0}};
    AugmentOptions a;
    // perturb_nodes on copies of the clean map, centre node 1.
    std::vector<NodePoint> nodes;
    std::vector<std::pair<int, int>> out;
    int v = 1;
    auto perturb = [&](std::uint64_t seed) {
        nodes = clean;
        out = clean_out;
        v = 1;
        std::mt19937_64 rng(seed);
        perturb_nodes(nodes, out, v, rng, a);
    };
    {
        // No noise: unchanged.
        perturb(3);
        ASSERT_EQ(nodes.size(), clean.size());
        EXPECT_EQ(v, 1);
        EXPECT_EQ(out, clean_out);
        for (std::size_t i = 0; i < nodes.size(); ++i) EXPECT_EQ(nodes[i].x, clean[i].x);
    }
    {
        // Every changepoint but the centre dropped: the destination stays, with its edge.
        a.node_drop = 1.0;
        perturb(3);
        ASSERT_EQ(nodes.size(), 2u);
        EXPECT_EQ(v, 0);
        EXPECT_EQ(nodes[1].x, 100);
        EXPECT_TRUE(nodes[1].destination);
        ASSERT_EQ(out.size(), 1u);
        EXPECT_EQ(out[0], std::make_pair(1, 4));
    }
    {
        // A spurious changepoint beside every changepoint, in range, with no edges; jitter
        // moves changepoints but never destinations.
        a.node_drop = 0;
        a.node_spurious = 1.0;
        a.node_jitter = 2.0;
        a.spurious_min = 15;
        a.spurious_max = 40;
        perturb(5);
        ASSERT_EQ(nodes.size(), 7u);  // 3 changepoints x 2 + 1 destination
        EXPECT_EQ(v, 2);              // 0, its spurious twin, then the centre
        int destinations = 0;
        for (const auto& n : nodes) destinations += n.destination ? 1 : 0;
        EXPECT_EQ(destinations, 1);
        EXPECT_EQ(nodes[4].x, 100);  // the destination, unmoved
        EXPECT_EQ(nodes[4].y, 0);
        const double d = std::hypot(nodes[1].x - 0, nodes[1].y - 0);
        EXPECT_GE(d, 15 - 1e-9);
        EXPECT_LE(d, 40 + 1e-9);
        EXPECT_NE(nodes[2].x, 50);  // the centre moved
        ASSERT_EQ(out.size(), 3u);
        EXPECT_EQ(out[0], std::make_pair(0, 1));
        EXPECT_EQ(out[1], std::make_pair(4, 4));
        EXPECT_EQ(out[2], std::make_pair(5, 0));
    }
}
