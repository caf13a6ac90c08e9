#include "sam/edges/sinkhorn.hpp"

#include <cmath>
#include <stdexcept>

namespace sam::edges {

namespace {

// Padded couplings and log marginals for scores (B, K, N).
struct Problem {
    torch::Tensor couplings;  // (B, K+1, N+1)
    torch::Tensor log_mu;     // (B, K+1)
    torch::Tensor log_nu;     // (B, N+1)
    double norm;              // -log(K + N)
};

Problem make_problem(const torch::Tensor& scores, const torch::Tensor& dustbin, const torch::Tensor& valid) {
    if (scores.dim() != 3) throw std::invalid_argument("log_sinkhorn: scores must be (B, K, N)");
    const int64_t b = scores.size(0), k = scores.size(1), n = scores.size(2);
    auto s = scores;
    if (valid.defined()) {
        if (valid.dim() != 2 || valid.size(0) != b || valid.size(1) != k)
            throw std::invalid_argument("log_sinkhorn: valid must be (B, K)");
        // A padding row must carry its unit mass to the dustbin: make every real class
        // unreachable for it. A large finite value keeps gradients finite.
        s = s.masked_fill(valid.logical_not().unsqueeze(2), -1e4);
    }
    auto alpha = dustbin.reshape({1, 1, 1}).to(s.dtype());
    auto bins_col = alpha.expand({b, k, 1});
    auto bins_row = alpha.expand({b, 1, n + 1});
    auto couplings = torch::cat({torch::cat({s, bins_col}, 2), bins_row}, 1);
    const double norm = -std::log(static_cast<double>(k + n));
    auto opts = s.options();
    auto log_mu = torch::cat({torch::full({k}, norm, opts), torch::full({1}, std::log(static_cast<double>(n)) + norm, opts)})
                      .unsqueeze(0).expand({b, k + 1});
    auto log_nu = torch::cat({torch::full({n}, norm, opts), torch::full({1}, std::log(static_cast<double>(k)) + norm, opts)})
                      .unsqueeze(0).expand({b, n + 1});
    return {couplings, log_mu, log_nu, norm};
}

}  // namespace

torch::Tensor log_sinkhorn(const torch::Tensor& scores, const torch::Tensor& dustbin, int iterations,
                           const torch::Tensor& valid) {
    auto p = make_problem(scores, dustbin, valid);
    auto u = torch::zeros_like(p.log_mu);
    auto v = torch::zeros_like(p.log_nu);
    for (int i = 0; i < iterations; ++i) {
        u = p.log_mu - torch::logsumexp(p.couplings + v.unsqueeze(1), 2);
        v = p.log_nu - torch::logsumexp(p.couplings + u.unsqueeze(2), 1);
    }
    // Undo the 1/(K+N) normalisation so that real rows and columns sum to 1.
    return p.couplings + u.unsqueeze(2) + v.unsqueeze(1) - p.norm;
}

torch::Tensor sinkhorn_converged(const torch::Tensor& scores, const torch::Tensor& dustbin,
                                 const SinkhornOptions& options, const torch::Tensor& valid, int* iterations_used) {
    torch::NoGradGuard no_grad;
    auto p = make_problem(scores.to(torch::kFloat64), dustbin.to(torch::kFloat64), valid);
    auto u = torch::zeros_like(p.log_mu);
    auto v = torch::zeros_like(p.log_nu);
    int it = 0;
    for (; it < options.max_iterations; ++it) {
        u = p.log_mu - torch::logsumexp(p.couplings + v.unsqueeze(1), 2);
        v = p.log_nu - torch::logsumexp(p.couplings + u.unsqueeze(2), 1);
        // After the column update the columns are exact; the rows measure convergence. Checking
        // costs a reduction and a sync: every 10 iterations is enough.
        if ((it + 1) % 10 != 0 && it + 1 < options.max_iterations) continue;
        auto rows = torch::logsumexp(p.couplings + u.unsqueeze(2) + v.unsqueeze(1), 2);
        const double err = (rows.exp() - p.log_mu.exp()).abs().max().item<double>() * std::exp(-p.norm);
        if (err < options.tolerance) {
            ++it;
            break;
        }
    }
    if (iterations_used) *iterations_used = it;
    return (p.couplings + u.unsqueeze(2) + v.unsqueeze(1) - p.norm).exp().to(scores.dtype());
}

torch::Tensor assignment_loss(const torch::Tensor& log_plan, const torch::Tensor& target,
                              const torch::Tensor& row_weight) {
    if (log_plan.sizes() != target.sizes()) throw std::invalid_argument("assignment_loss: shapes differ");
    auto a = target.to(log_plan.dtype());
    if (row_weight.defined()) a = a * row_weight.to(log_plan.dtype()).unsqueeze(2);
    auto norm = a.pow(2).sum({1, 2}).clamp_min(1.0);
    return (-(a * log_plan).sum({1, 2}) / norm).mean();
}

torch::Tensor target_assignment(const std::vector<int>& cls, int num_classes) {
    const auto k = static_cast<int64_t>(cls.size());
    auto t = torch::zeros({k + 1, num_classes + 1});
    std::vector<bool> used(static_cast<std::size_t>(num_classes), false);
    auto acc = t.accessor<float, 2>();
    for (int64_t i = 0; i < k; ++i) {
        const int c = cls[static_cast<std::size_t>(i)];
        if (c < 0) {
            acc[i][num_classes] = 1;
            continue;
        }
        if (c >= num_classes) throw std::invalid_argument("target_assignment: class out of range");
        if (used[static_cast<std::size_t>(c)]) throw std::invalid_argument("target_assignment: class claimed twice");
        used[static_cast<std::size_t>(c)] = true;
        acc[i][c] = 1;
    }
    for (int c = 0; c < num_classes; ++c)
        if (!used[static_cast<std::size_t>(c)]) acc[k][c] = 1;
    return t;
}

}  // namespace sam::edges
