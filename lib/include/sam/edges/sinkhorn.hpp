// Differentiable optimal-transport layer of phi_edge (the paper's "Edge prediction"; Cuturi 2013;
// dustbin padding as in SuperGlue, Sarlin et al. 2020).
//
// A score matrix S (B, K, N) scores neighbour k of a node against output class n (a behaviour in a
// heading slot). It is padded with a dustbin row and column holding one learned score alpha, and
// log-domain Sinkhorn iterations scale exp(S) towards the marginals
//   rows:    1 for each of the K neighbours, N for the dustbin row,
//   columns: 1 for each of the N classes,    K for the dustbin column,
// so that every neighbour is matched to at most one class and every class to at most one
// neighbour: the SAM's structural constraint (one out-edge per behaviour per heading slot).
#pragma once

#include <torch/torch.h>

namespace sam::edges {

struct SinkhornOptions {
    // Iterations in training (a fixed count keeps the graph and the gradients deterministic).
    int iterations = 20;
    // At inference: iterate until the largest marginal error (in probability) is below
    // tolerance, at most max_iterations times.
    double tolerance = 1e-6;
    int max_iterations = 1000;
};

// Log of the transport plan, (B, K+1, N+1), scaled so that exp() of it is the soft assignment
// (rows of real neighbours sum to 1, columns of real classes sum to 1 at convergence).
// scores: (B, K, N); dustbin: a scalar tensor (learned); valid: optional (B, K) bool, false for
// padding rows (fewer than K neighbours), which are forced into the dustbin. Runs exactly
// `iterations` iterations; differentiable in scores and dustbin.
torch::Tensor log_sinkhorn(const torch::Tensor& scores, const torch::Tensor& dustbin, int iterations,
                           const torch::Tensor& valid = {});

// As log_sinkhorn, iterating to convergence (options.tolerance, options.max_iterations), under
// no_grad. Returns the soft assignment exp(log plan), (B, K+1, N+1).
torch::Tensor sinkhorn_converged(const torch::Tensor& scores, const torch::Tensor& dustbin,
                                 const SinkhornOptions& options = {}, const torch::Tensor& valid = {},
                                 int* iterations_used = nullptr);

// The paper's equation (2): -1/||A||_F^2 * sum a_kn log x_kn over the padded plan, where A is
// the ground-truth 0/1 assignment (B, K+1, N+1) including the dustbin entries of unmatched
// neighbours and classes. row_weight (B, K+1) may zero the rows of padding neighbours (their
// dustbin entry is trivially right). Returns the mean over the batch of the per-sample losses.
torch::Tensor assignment_loss(const torch::Tensor& log_plan, const torch::Tensor& target,
                              const torch::Tensor& row_weight = {});

// The ground-truth padded assignment (K+1, N+1) from per-neighbour classes: cls[k] in [0, N)
// or -1 for no edge. Unmatched classes go to the dustbin row. Throws std::invalid_argument if
// two neighbours claim one class.
torch::Tensor target_assignment(const std::vector<int>& cls, int num_classes);

}  // namespace sam::edges
