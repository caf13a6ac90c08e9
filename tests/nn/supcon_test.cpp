#include <cmath>

#include <gtest/gtest.h>

#include "sam/nn/supcon.hpp"

using sam::nn::supcon_loss;

// Two identical unit vectors of class 0 and an orthogonal one of class 1, T = 1.
// Anchor 1: positive 2 (dot 1), other 3 (dot 0): l = -log(e / (e + 1)) = log(e + 1) - 1.
// Anchor 2: the same. Anchor 3 has no positive and is left out. Mean = log(e + 1) - 1 = 0.3132617.
TEST(SupCon, HandComputedThreePoints) {
    auto z = torch::tensor({{1.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, 1.0f}});
    auto y = torch::tensor({0, 0, 1}, torch::kLong);
    EXPECT_NEAR(supcon_loss(z, y, 1.0).item<double>(), 0.3132617, 1e-6);
    // T = 0.5: dots become 2 and 0: log(e^2 + 1) - 2 = 0.1269280.
    EXPECT_NEAR(supcon_loss(z, y, 0.5).item<double>(), 0.1269280, 1e-6);
}

// Four points at T = 0.1 (the paper's temperature), labels 0 0 1 1:
// z1=(1,0) z2=(.6,.8) z3=(0,1) z4=(-.6,.8). Dots/T from z1: 6, 0, -6 ->
// l1 = log(1 + e^-6 + e^-12) = 0.0024818; z2: dots 6, 8, 2.8 -> l2 = log(e^6+e^8+e^2.8) - 6 = 2.1317752;
// z3: 0, 8, 8 -> l3 = log(1 + 2 e^8) - 8 = 0.6933149; z4: -6, 2.8, 8 -> l4 = 0.0055022.
// Mean = 0.7082685.
TEST(SupCon, HandComputedFourPointsPaperTemperature) {
    auto z = torch::tensor({{1.0, 0.0}, {0.6, 0.8}, {0.0, 1.0}, {-0.6, 0.8}}, torch::kFloat64);
    auto y = torch::tensor({0, 0, 1, 1}, torch::kLong);
    EXPECT_NEAR(supcon_loss(z, y, 0.1).item<double>(), 0.7082685, 1e-6);
}

TEST(SupCon, NoPositivesGivesZeroAndGradientFlows) {
    auto z = torch::tensor({{1.0f, 0.0f}, {0.0f, 1.0f}});
    EXPECT_EQ(supcon_loss(z, torch::tensor({0, 1}, torch::kLong)).item<double>(), 0.0);
    auto w = torch::randn({6, 4}, torch::requires_grad());
    auto f = torch::nn::functional::normalize(w, torch::nn::functional::NormalizeFuncOptions().dim(1));
    auto loss = supcon_loss(f, torch::tensor({0, 0, 1, 1, 0, 1}, torch::kLong));
    loss.backward();
    EXPECT_TRUE(w.grad().defined());
    EXPECT_GT(w.grad().abs().sum().item<double>(), 0.0);
}

TEST(SupCon, RejectsBadShapes) {
    EXPECT_THROW(supcon_loss(torch::zeros({3, 2}), torch::zeros({2}, torch::kLong)), std::invalid_argument);
    EXPECT_THROW(supcon_loss(torch::zeros({3, 2}), torch::zeros({3}, torch::kLong), 0.0), std::invalid_argument);
}
