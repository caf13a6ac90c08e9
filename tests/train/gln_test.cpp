// The GLN trainer: the exported file scored by the torch-free nav::Gln equals the LibTorch
// forward; training learns a small separable task; seeds give identical files; SLS-Aug
// behaviour noise changes training but not the model's shapes.
#include <cmath>
#include <filesystem>
#include <random>

#include <unistd.h>

#include <gtest/gtest.h>

#include "sam/error.hpp"
#include "sam/io/file.hpp"
#include "sam/nav/gln.hpp"
#include "sam/train/gln_trainer.hpp"

using namespace sam;

namespace {

class TempDir {
public:
    TempDir() : m_path(std::filesystem::temp_directory_path() / ("sam_gln_train_" + std::to_string(::getpid()) + "_" +
                                                                 std::to_string(counter()++))) {
        std::filesystem::create_directories(m_path);
    }
    ~TempDir() { std::filesystem::remove_all(m_path); }
    std::string file(const std::string& name) const { return (m_path / name).string(); }

private:
    static int& counter() {
        static int c = 0;
        return c;
    }
    std::filesystem::path m_path;
};

nav::Crop random_crop(int edges, int behaviours, std::mt19937& rng, bool distinct = false) {
    nav::Crop c;
    const int nodes = std::max(2, edges * 2 / 3 + 1);
    for (int i = 0; i < nodes; ++i) {
        c.nodes.push_back(static_cast<NodeId>(i));
        c.node_kind.push_back(static_cast<int>(rng() % 4 == 0));
    }
    std::vector<int> beh(static_cast<std::size_t>(behaviours));
    for (int b = 0; b < behaviours; ++b) beh[static_cast<std::size_t>(b)] = b;
    std::shuffle(beh.begin(), beh.end(), rng);
    for (int k = 0; k < edges; ++k) {
        c.edges.push_back(EdgeId{});  // the GLN reads only the count
        const int s = static_cast<int>(rng() % static_cast<unsigned>(nodes));
        int d = static_cast<int>(rng() % static_cast<unsigned>(nodes - 1));
        if (d >= s) ++d;
        c.edge_src.push_back(s);
        c.edge_dst.push_back(d);
        c.edge_behaviour.push_back(distinct ? beh[static_cast<std::size_t>(k)] : static_cast<int>(rng() % static_cast<unsigned>(behaviours)));
        c.edge_slot.push_back(0);
    }
    c.centre = 0;
    return c;
}

std::vector<float> random_frames(int n, std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.0f, 4.5f);
    std::vector<float> f(static_cast<std::size_t>(n));
    for (auto& v : f) v = rng() % 10 == 0 ? 0.0f : u(rng);
    return f;
}

// A separable task: crops of 2..6 edges with distinct behaviours (of 6); the frames show a near
// obstacle in the column band of the target edge's behaviour, and (near = 1) a close wall at the
// right end in the last half of the frames.
std::vector<train::GlnSample> separable(int count, const train::GlnTrainOptions& o, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> noise(0.0f, 0.15f);
    std::vector<train::GlnSample> out;
    const int band = o.columns / (o.behaviours + 1);
    for (int i = 0; i < count; ++i) {
        train::GlnSample s;
        s.crop = random_crop(2 + static_cast<int>(rng() % 5), o.behaviours, rng, true);
        s.target = static_cast<int>(rng() % s.crop.edges.size());
        s.near = static_cast<int>(rng() % 2);
        const int b = s.crop.edge_behaviour[static_cast<std::size_t>(s.target)];
        s.frames.resize(static_cast<std::size_t>(o.frames * o.columns));
        for (int t = 0; t < o.frames; ++t)
            for (int c = 0; c < o.columns; ++c) {
                float d = 3.0f + noise(rng);
                if (c >= b * band && c < (b + 1) * band) d = 1.0f + noise(rng);
                if (s.near && t >= o.frames / 2 && c >= o.behaviours * band) d = 0.6f + 0.3f * noise(rng);
                if (rng() % 20 == 0) d = 0.0f;  // dropouts
                s.frames[static_cast<std::size_t>(t * o.columns + c)] = d;
            }
        out.push_back(std::move(s));
    }
    return out;
}

train::GlnTrainOptions small_options() {
    train::GlnTrainOptions o;
    o.frames = 4;
    o.columns = 56;
    o.feature = 32;
    o.hidden = 32;
    o.behaviours = 6;
    o.epochs = 12;
    o.batch = 32;
    o.lr = 3e-3;
    o.seed = 5;
    o.threads = 1;
    return o;
}

// The LibTorch forward of single crops vs nav::Gln on the exported bytes.
void expect_equivalent(const nav::GlnArchitecture& a, std::uint64_t seed) {
    torch::manual_seed(seed);
    train::GlnNet net(a);
    net->eval();
    const auto g = nav::Gln::parse(train::serialize_gln(net, {}), "eq.gln");
    std::mt19937 rng(static_cast<unsigned>(seed));
    std::vector<train::GlnSample> samples;
    for (int edges : {1, 3, 17, 60, 120}) {
        train::GlnSample s;
        s.frames = random_frames(a.frames * a.columns, rng);
        s.crop = random_crop(edges, a.behaviours, rng);
        s.target = 0;
        samples.push_back(std::move(s));
    }
    std::vector<const train::GlnSample*> all;
    for (const auto& s : samples) all.push_back(&s);
    torch::NoGradGuard no_grad;
    const auto batch = net->make_batch(all);  // all crops in one batch: exercises the offsets
    const auto out = net->forward(batch);
    double worst = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
        const auto s = g.score(samples[i].frames, samples[i].crop);
        const int e0 = batch.edge_offset[i];
        ASSERT_EQ(s.edge_logits.size(), samples[i].crop.edges.size());
        ASSERT_EQ(s.near_logits.size(), a.proximity ? samples[i].crop.edges.size() : 0u);
        for (std::size_t k = 0; k < s.edge_logits.size(); ++k) {
            const double ref = out.edge_logits[e0 + static_cast<int>(k)].item<double>();
            worst = std::max(worst, std::abs(ref - s.edge_logits[k]));
            EXPECT_NEAR(s.edge_logits[k], ref, 1e-4) << "crop " << i << " edge " << k;
            if (a.proximity) {
                const double nref = out.near_logits[e0 + static_cast<int>(k)].item<double>();
                worst = std::max(worst, std::abs(nref - s.near_logits[k]));
                EXPECT_NEAR(s.near_logits[k], nref, 1e-4) << "crop " << i << " edge " << k;
            }
        }
    }
    std::cerr << "max |torch - nav::Gln| = " << worst << "\n";
}

}  // namespace

TEST(GlnTrainer, ExportedFileScoresLikeTheTorchModel) {
    expect_equivalent(nav::GlnArchitecture{}, 1);  // the defaults: T 10, C 192, F 64, H 64
    nav::GlnArchitecture odd;
    odd.frames = 3;
    odd.columns = 37;
    odd.feature = 20;
    odd.hidden = 24;
    odd.blocks = 3;
    odd.behaviours = 5;
    expect_equivalent(odd, 2);
    odd.proximity = false;
    odd.blocks = 1;
    expect_equivalent(odd, 3);
}

TEST(GlnTrainer, LearnsASeparableTask) {
    TempDir dir;
    const auto o = small_options();
    const auto train_set = separable(384, o, 1), val_set = separable(128, o, 2);
    std::vector<std::string> lines;
    const auto report = train::train_gln(train_set, val_set, o, dir.file("m.gln"), false,
                                         [&](const std::string& l) { lines.push_back(l); });
    ASSERT_EQ(report.epochs.size(), 12u);
    EXPECT_EQ(lines.size(), 12u);
    const auto last = report.last();
    std::cerr << lines.back() << "\n";
    // Chance is about 0.29 for edges (1/E over E = 2..6) and 0.5 for proximity.
    EXPECT_GE(last.val_edge_accuracy, 0.75);
    EXPECT_GE(last.val_near_accuracy, 0.75);
    EXPECT_LT(last.train_loss, report.epochs.front().train_loss);

    // The file: loads torch-free, its card has the metrics, and its argmax agrees with the
    // trainer's validation accuracy.
    const auto g = nav::Gln::load(dir.file("m.gln"));
    EXPECT_EQ(g.card().at("metrics").at("val_edge_accuracy").get<double>(), last.val_edge_accuracy);
    EXPECT_EQ(g.card().at("architecture").at("behaviours"), 6);
    EXPECT_EQ(g.card().at("training").at("samples").at("train"), 384);
    int correct = 0;
    for (const auto& s : val_set) {
        const auto sc = g.score(s.frames, s.crop);
        const auto best = std::max_element(sc.edge_logits.begin(), sc.edge_logits.end()) - sc.edge_logits.begin();
        correct += best == s.target;
    }
    EXPECT_NEAR(correct / 128.0, last.val_edge_accuracy, 1.5 / 128);

    EXPECT_THROW(train::train_gln(train_set, val_set, o, dir.file("m.gln"), false), IoError);
}

TEST(GlnTrainer, SameSeedSameBytes) {
    TempDir dir;
    auto o = small_options();
    o.epochs = 2;
    o.behaviour_noise_p = 0.3;
    const auto data = separable(80, o, 3);
    train::train_gln(data, {}, o, dir.file("a.gln"), false);
    train::train_gln(data, {}, o, dir.file("b.gln"), false);
    o.seed = 6;
    train::train_gln(data, {}, o, dir.file("c.gln"), false);
    EXPECT_EQ(io::read_all(dir.file("a.gln")), io::read_all(dir.file("b.gln")));
    EXPECT_NE(io::read_all(dir.file("a.gln")), io::read_all(dir.file("c.gln")));
}

TEST(GlnTrainer, BehaviourNoiseChangesTrainingNotShapes) {
    TempDir dir;
    auto o = small_options();
    o.epochs = 2;
    const auto data = separable(80, o, 4);
    const auto copy = data;
    train::train_gln(data, {}, o, dir.file("clean.gln"), false);
    o.behaviour_noise_p = 0.5;
    train::train_gln(data, {}, o, dir.file("noisy.gln"), false);
    for (std::size_t i = 0; i < data.size(); ++i) EXPECT_EQ(data[i].crop.edge_behaviour, copy[i].crop.edge_behaviour);
    const auto clean = nav::Gln::load(dir.file("clean.gln")), noisy = nav::Gln::load(dir.file("noisy.gln"));
    EXPECT_EQ(clean.architecture(), noisy.architecture());
    EXPECT_EQ(noisy.card().at("training").at("behaviour_noise_p").get<double>(), 0.5);
    const auto a = clean.score(data[0].frames, data[0].crop), b = noisy.score(data[0].frames, data[0].crop);
    EXPECT_EQ(a.edge_logits.size(), b.edge_logits.size());
    EXPECT_NE(a.edge_logits, b.edge_logits);
    EXPECT_NE(io::read_all(dir.file("clean.gln")), io::read_all(dir.file("noisy.gln")));
}

TEST(GlnTrainer, HeuristicBaselineHasNoProximityHead) {
    TempDir dir;
    auto o = small_options();
    o.epochs = 1;
    o.proximity = false;
    const auto data = separable(40, o, 5);
    const auto report = train::train_gln(data, data, o, dir.file("heu.gln"), false);
    EXPECT_TRUE(std::isnan(report.last().val_near_accuracy));
    const auto g = nav::Gln::load(dir.file("heu.gln"));
    EXPECT_FALSE(g.has_proximity());
    EXPECT_FALSE(g.card().at("architecture").at("proximity").get<bool>());
    EXPECT_TRUE(g.score(data[0].frames, data[0].crop).near_logits.empty());
}

TEST(GlnTrainer, RejectsBadSamplesAndOptions) {
    TempDir dir;
    auto o = small_options();
    auto data = separable(4, o, 6);
    data[2].target = 99;
    try {
        train::train_gln(data, {}, o, dir.file("x.gln"), false);
        FAIL() << "no exception";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("training sample 2"), std::string::npos) << e.what();
    }
    data = separable(4, o, 6);
    data[1].frames.pop_back();
    EXPECT_THROW(train::train_gln(data, {}, o, dir.file("x.gln"), false), std::invalid_argument);
    data = separable(4, o, 6);
    o.behaviour_noise_p = 1.5;
    EXPECT_THROW(train::train_gln(data, {}, o, dir.file("x.gln"), false), std::invalid_argument);
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.gln")));
}
