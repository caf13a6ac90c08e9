#include <gtest/gtest.h>

#include "sam/nn/mlp.hpp"
#include "sam/nn/mobilenet.hpp"

using namespace sam::nn;

TEST(MobileNetV2, ShapesAndStride) {
    torch::manual_seed(1);
    MobileNetV2 net(MobileNetV2Options(3).width_mult(0.35));
    EXPECT_EQ(net->total_stride(), 4);
    EXPECT_EQ(net->output_size(61), 1);
    net->eval();
    auto y = net->forward(torch::rand({2, 3, 61, 61}));
    EXPECT_EQ(y.size(0), 2);
    EXPECT_EQ(y.size(1), net->out_channels());
    EXPECT_EQ(y.size(2), 1);
    EXPECT_EQ(y.size(3), 1);
}

TEST(MobileNetV2, ConfigurableInputChannelsAndSamePadding) {
    MobileNetV2 net(MobileNetV2Options(13).valid_padding(false).stages({{1, 16, 1, 1}, {6, 24, 2, 2}}));
    net->eval();
    auto y = net->forward(torch::rand({1, 13, 32, 32}));
    EXPECT_EQ(y.size(2), 8);
    EXPECT_EQ(net->output_size(32), 8);
}

// The property dense node scoring rests on: with valid padding, the encoder run over a whole
// image equals separate patch passes at lattice points (multiples of the stride).
TEST(MobileNetV2, DenseEqualsPatchesAtLatticePoints) {
    torch::manual_seed(2);
    MobileNetV2 net(MobileNetV2Options(3).width_mult(0.35));
    net->eval();
    torch::NoGradGuard no_grad;
    auto image = torch::rand({1, 3, 61 + 4 * 5, 61 + 4 * 3});
    auto dense = net->forward(image);
    ASSERT_EQ(dense.size(2), 6);
    ASSERT_EQ(dense.size(3), 4);
    for (int j = 0; j < 6; ++j)
        for (int i = 0; i < 4; ++i) {
            auto patch = image.slice(2, 4 * j, 4 * j + 61).slice(3, 4 * i, 4 * i + 61);
            auto f = net->forward(patch);
            EXPECT_LT((f.flatten() - dense.select(2, j).select(2, i).flatten()).abs().max().item<double>(), 1e-4);
        }
}

TEST(MobileNetV2, OptionsJsonRoundTrip) {
    auto o = MobileNetV2Options(4).width_mult(0.5).stages({{1, 16, 1, 1}, {6, 24, 2, 2}});
    auto back = MobileNetV2Options::from_json(o.to_json());
    EXPECT_EQ(back.in_channels(), 4);
    EXPECT_EQ(back.width_mult(), 0.5);
    EXPECT_EQ(back.stages(), o.stages());
    auto bad = o.to_json();
    bad["stages"][0] = 3;
    EXPECT_THROW(MobileNetV2Options::from_json(bad), std::invalid_argument);
}

TEST(MlpHead, FlatAndDenseAgree) {
    torch::manual_seed(3);
    MlpHead head(8, std::vector<int>{16, 8, 4}, 1);
    auto x = torch::rand({5, 8});
    auto flat = head->forward(x);
    auto dense = head->forward(x.unsqueeze(-1).unsqueeze(-1));
    EXPECT_EQ(flat.sizes(), (std::vector<int64_t>{5, 1}));
    EXPECT_TRUE(torch::allclose(flat, dense.flatten(1)));
}
