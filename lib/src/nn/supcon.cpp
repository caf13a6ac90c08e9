#include "sam/nn/supcon.hpp"

#include <stdexcept>

namespace sam::nn {

torch::Tensor supcon_loss(const torch::Tensor& features, const torch::Tensor& labels, double temperature) {
    if (features.dim() != 2 || labels.dim() != 1 || features.size(0) != labels.size(0))
        throw std::invalid_argument("supcon_loss: features must be (N, D) and labels (N)");
    if (temperature <= 0) throw std::invalid_argument("supcon_loss: temperature must be positive");
    const int64_t n = features.size(0);
    auto logits = torch::matmul(features, features.t()) / temperature;
    auto self = torch::eye(n, torch::TensorOptions().dtype(torch::kBool).device(features.device()));
    // Subtracting the row maximum changes no ratio and keeps exp() finite.
    logits = logits - std::get<0>(logits.masked_fill(self, -1e9).max(1, true)).detach();
    auto denom = torch::logsumexp(logits.masked_fill(self, -1e9), 1, true);
    auto log_prob = logits - denom;
    auto same = labels.unsqueeze(0).eq(labels.unsqueeze(1)) & self.logical_not();
    auto pos = same.to(features.dtype());
    auto count = pos.sum(1);
    auto has = count > 0;
    if (!has.any().item<bool>()) return torch::zeros({}, features.options());
    auto per_anchor = -(log_prob * pos).sum(1) / count.clamp_min(1);
    return per_anchor.masked_select(has).mean();
}

}  // namespace sam::nn
