#include <gtest/gtest.h>
#include <torch/torch.h>

#include "sam/edges/sinkhorn.hpp"

using namespace sam::edges;

namespace {
torch::Tensor random_scores(int64_t b, int64_t k, int64_t n, double spread = 2.0) {
    torch::manual_seed(7);
    return torch::randn({b, k, n}, torch::kFloat64) * spread;
}
}  // namespace

TEST(Sinkhorn, MarginalsAtConvergence) {
    auto s = random_scores(3, 10, 6);
    auto alpha = torch::tensor(0.3, torch::kFloat64);
    int used = 0;
    auto p = sinkhorn_converged(s, alpha, {}, {}, &used);
    ASSERT_EQ(p.sizes(), (std::vector<int64_t>{3, 11, 7}));
    auto rows = p.slice(1, 0, 10).sum(2);
    auto cols = p.slice(2, 0, 6).sum(1);
    EXPECT_TRUE(torch::allclose(rows, torch::ones_like(rows), 1e-5, 1e-5));
    EXPECT_TRUE(torch::allclose(cols, torch::ones_like(cols), 1e-5, 1e-5));
    // Dustbin row holds N units in total, dustbin column K.
    EXPECT_NEAR(p[0].select(0, 10).sum().item<double>(), 6.0, 1e-4);
    EXPECT_NEAR(p[0].select(1, 6).sum().item<double>(), 10.0, 1e-4);
    EXPECT_LT(used, 1000);
}

TEST(Sinkhorn, FixedIterationsApproachConvergedPlan) {
    auto s = random_scores(2, 5, 6);
    auto alpha = torch::tensor(1.0, torch::kFloat64);
    auto a = log_sinkhorn(s, alpha, 200).exp();
    auto b = sinkhorn_converged(s, alpha);
    EXPECT_TRUE(torch::allclose(a, b, 1e-6, 1e-6));
}

TEST(Sinkhorn, GradientMatchesFiniteDifferences) {
    auto s = random_scores(2, 4, 6, 1.0).requires_grad_(true);
    auto alpha = torch::tensor(0.5, torch::kFloat64).requires_grad_(true);
    torch::manual_seed(3);
    auto w = torch::randn({2, 5, 7}, torch::kFloat64);  // a random linear functional of the plan
    auto f = [&](const torch::Tensor& x, const torch::Tensor& a) { return (log_sinkhorn(x, a, 20) * w).sum(); };
    f(s, alpha).backward();
    const double h = 1e-6;
    auto sd = s.detach().clone();
    auto gs = s.grad();
    for (int64_t i = 0; i < sd.numel(); ++i) {
        auto plus = sd.clone(), minus = sd.clone();
        plus.view(-1)[i] += h;
        minus.view(-1)[i] -= h;
        torch::NoGradGuard ng;
        const double num = (f(plus, alpha.detach()) - f(minus, alpha.detach())).item<double>() / (2 * h);
        EXPECT_NEAR(gs.view(-1)[i].item<double>(), num, 1e-6 * std::max(1.0, std::abs(num))) << "score " << i;
    }
    torch::NoGradGuard ng;
    const double a0 = alpha.item<double>();
    const double num = (f(sd, torch::tensor(a0 + h, torch::kFloat64)) - f(sd, torch::tensor(a0 - h, torch::kFloat64))).item<double>() / (2 * h);
    EXPECT_NEAR(alpha.grad().item<double>(), num, 1e-6 * std::max(1.0, std::abs(num)));
}

TEST(Sinkhorn, DustbinTakesUnmatchedNeighbours) {
    // Neighbour 0 strongly prefers class 2; neighbour 1 scores everything far below the
    // dustbin: it must end in the dustbin, and the other classes too.
    auto s = torch::full({1, 2, 6}, -10.0, torch::kFloat64);
    s[0][0][2] = 10.0;
    auto p = sinkhorn_converged(s, torch::tensor(0.0, torch::kFloat64));
    EXPECT_GT(p[0][0][2].item<double>(), 0.99);
    EXPECT_GT(p[0][1][6].item<double>(), 0.99);
    for (int c = 0; c < 6; ++c)
        if (c != 2) {
            EXPECT_GT(p[0][2][c].item<double>(), 0.99) << c;
        }
    // A higher dustbin score takes even neighbour 0's match.
    auto q = sinkhorn_converged(s, torch::tensor(30.0, torch::kFloat64));
    EXPECT_LT(q[0][0][2].item<double>(), 0.01);
}

TEST(Sinkhorn, OneNeighbourPerClass) {
    // Two neighbours both prefer class 0: only one gets it.
    auto s = torch::zeros({1, 2, 3}, torch::kFloat64);
    s[0][0][0] = 8.0;
    s[0][1][0] = 6.0;
    s[0][1][1] = 5.0;
    auto p = sinkhorn_converged(s, torch::tensor(0.0, torch::kFloat64));
    EXPECT_GT(p[0][0][0].item<double>(), 0.5);
    EXPECT_LT(p[0][1][0].item<double>(), 0.5);
    EXPECT_GT(p[0][1][1].item<double>(), 0.5);
}

TEST(Sinkhorn, PaddingRowsGoToTheDustbin) {
    auto s = random_scores(1, 4, 6);
    auto valid = torch::tensor({true, true, false, false}).reshape({1, 4});
    auto p = sinkhorn_converged(s, torch::tensor(0.0, torch::kFloat64), {}, valid);
    EXPECT_GT(p[0][2][6].item<double>(), 0.999);
    EXPECT_GT(p[0][3][6].item<double>(), 0.999);
    auto g = s.clone().requires_grad_(true);
    auto lp = log_sinkhorn(g, torch::tensor(0.0, torch::kFloat64), 20, valid);
    lp.sum().backward();
    EXPECT_TRUE(torch::isfinite(g.grad()).all().item<bool>());
}

TEST(AssignmentLoss, EquationTwo) {
    auto t = target_assignment({2, -1}, 3);
    ASSERT_EQ(t.sizes(), (std::vector<int64_t>{3, 4}));
    EXPECT_EQ(t[0][2].item<float>(), 1);
    EXPECT_EQ(t[1][3].item<float>(), 1);
    EXPECT_EQ(t[2][0].item<float>(), 1);
    EXPECT_EQ(t[2][1].item<float>(), 1);
    EXPECT_EQ(t.sum().item<float>(), 4);
    // With a plan of all log 0.5, the loss is -log 0.5 (normalised by ||A||^2 = 4).
    auto lp = torch::full({1, 3, 4}, std::log(0.5));
    EXPECT_NEAR(assignment_loss(lp, t.unsqueeze(0)).item<double>(), -std::log(0.5), 1e-6);
    EXPECT_THROW(target_assignment({1, 1}, 3), std::invalid_argument);
}
