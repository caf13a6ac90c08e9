// MLP heads applied as 1x1 convolutions, so that the same weights score one pooled feature
// vector per patch (N, C, 1, 1) or a dense feature map (N, C, H, W).
#pragma once

#include <vector>

#include <torch/torch.h>

namespace sam::nn {

class MlpHeadImpl : public torch::nn::Module {
public:
    // in -> hidden[0] -> ... -> out, ReLU between layers, none after the last.
    MlpHeadImpl(int in, std::vector<int> hidden, int out);
    // (N, in, H, W) -> (N, out, H, W); (N, in) -> (N, out).
    torch::Tensor forward(const torch::Tensor& x);
    int in_features() const { return m_in; }
    int out_features() const { return m_out; }

private:
    torch::nn::ModuleList m_layers;
    int m_in;
    int m_out;
};
TORCH_MODULE(MlpHead);

}  // namespace sam::nn
