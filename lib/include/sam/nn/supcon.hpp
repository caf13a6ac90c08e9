// Supervised contrastive loss (Khosla et al. 2020, "Supervised Contrastive Learning", eq. 2,
// L^sup_out).
#pragma once

#include <torch/torch.h>

namespace sam::nn {

// features: (N, D), rows L2-normalised (the caller normalises; views of one sample are
// separate rows with the same label). labels: (N) integer class labels.
// For each anchor i with at least one positive p != i of its label:
//   l_i = -1/|P(i)| * sum_p log( exp(z_i.z_p / T) / sum_{a != i} exp(z_i.z_a / T) )
// Returns the mean of l_i over those anchors (0 when there is none). No base-temperature
// rescaling. Throws std::invalid_argument on shape mismatch or temperature <= 0.
torch::Tensor supcon_loss(const torch::Tensor& features, const torch::Tensor& labels,
                          double temperature = 0.1);

}  // namespace sam::nn
