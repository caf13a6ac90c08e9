// Trains a tiny phi_node on a few generated corridor drawings and checks that node prediction
// finds their junctions, on the training maps and on one it has not seen; plus checkpoint
// resume and seed determinism.
#include <filesystem>

#include <gtest/gtest.h>

#include "sam/nodes/predict.hpp"
#include "sam/train/node_trainer.hpp"
#include "synthetic_maps.hpp"

extern "C" {
const char* malloc_conf = "dirty_decay_ms:-1,muzzy_decay_ms:-1";
}

using namespace sam;

namespace {
train::NodeTrainOptions tiny_options() {
    train::NodeTrainOptions o;
    o.params = nodes::NodeModelParams::defaults_for("sketch");
    o.params.input_scale = 0.5;
    o.params.positive_radius = 6;
    o.params.cluster_radius = 12;
    o.params.match_radius = 10;
    o.params.threshold = 0.5;
    o.net.patch_size = 29;  // 58 native px
    o.net.encoder.width_mult(0.35).stages({{1, 16, 1, 1}, {6, 24, 2, 2}, {6, 32, 1, 1}});
    o.net.head_hidden = {32, 16, 8};
    o.sampler.positives_per_changepoint = 30;
    o.sampler.hard_width = 25;
    o.pretrain_steps = 30;
    o.finetune_steps = 120;
    o.batch = 32;
    o.pretrain_lr = 3e-3;
    o.finetune_lr = 3e-3;
    o.threads = 2;
    o.seed = 3;
    return o;
}

std::vector<cv::Point2d> predict(nodes::NodeModel& m, const cv::Mat& img) {
    std::vector<cv::Point2d> out;
    for (const auto& p : nodes::predict_changepoints(img, m, {})) out.emplace_back(p.x, p.y);
    return out;
}
}  // namespace

TEST(NodeTraining, TinyModelFindsJunctionsOfGeneratedMaps) {
    std::vector<train::TrainingMap> maps{test::corridor_map(1), test::corridor_map(2), test::corridor_map(3),
                                         test::corridor_map(4)};
    auto model = train::train_node_model(maps, tiny_options());
    EXPECT_TRUE(model.card["training"]["pretrain"].get<bool>());
    train::MatchCounts seen, unseen;
    for (auto& m : maps) seen += train::match_greedy(predict(model, m.image), m.changepoints, 10);
    auto held = test::corridor_map(99);
    unseen += train::match_greedy(predict(model, held.image), held.changepoints, 10);
    std::cerr << "seen P/R " << seen.precision() << " / " << seen.recall() << ", unseen P/R " << unseen.precision()
              << " / " << unseen.recall() << "\n";
    EXPECT_GE(seen.recall(), 0.8);
    EXPECT_GE(seen.precision(), 0.6);
    EXPECT_GE(unseen.recall(), 0.6);
}

TEST(NodeTraining, ResumeFromCheckpointEqualsUninterruptedRun) {
    std::vector<train::TrainingMap> maps{test::corridor_map(5)};
    auto o = tiny_options();
    o.pretrain_steps = 4;
    o.finetune_steps = 4;
    o.batch = 8;
    o.threads = 1;
    auto full = train::train_node_model(maps, o);
    const std::string ck = (std::filesystem::temp_directory_path() / "sam_train_resume_test.ckpt").string();
    std::filesystem::remove(ck);
    // Stop after 6 of 8 steps by running a shorter schedule? No: the schedule is part of the
    // run. Instead write checkpoints every 2 steps, then resume from the one after step 6.
    auto o2 = o;
    o2.checkpoint = ck;
    o2.checkpoint_every = 2;
    int calls = 0;
    o2.progress = [&](const train::TrainProgress&) {
        if (++calls == 6) throw std::runtime_error("interrupted");
    };
    EXPECT_THROW(train::train_node_model(maps, o2), std::runtime_error);
    o2.progress = nullptr;
    o2.resume = true;
    auto resumed = train::train_node_model(maps, o2);
    auto a = full.net->named_parameters(true);
    for (const auto& p : resumed.net->named_parameters(true)) EXPECT_TRUE(torch::equal(p.value(), a[p.key()])) << p.key();
    std::filesystem::remove(ck);
    std::filesystem::remove(ck + ".optim");
}

TEST(NodeTraining, SameSeedSameWeightsOnOneThread) {
    std::vector<train::TrainingMap> maps{test::corridor_map(6)};
    auto o = tiny_options();
    o.pretrain_steps = 3;
    o.finetune_steps = 3;
    o.batch = 8;
    o.threads = 1;
    auto a = train::train_node_model(maps, o);
    auto b = train::train_node_model(maps, o);
    auto pa = a.net->named_parameters(true);
    for (const auto& p : b.net->named_parameters(true)) EXPECT_TRUE(torch::equal(p.value(), pa[p.key()])) << p.key();
}
