#include "sam/nn/mlp.hpp"

#include <stdexcept>

namespace sam::nn {

MlpHeadImpl::MlpHeadImpl(int in, std::vector<int> hidden, int out) : m_in(in), m_out(out) {
    int prev = in;
    hidden.push_back(out);
    for (int width : hidden) {
        if (width < 1) throw std::invalid_argument("MLP layer width must be positive");
        m_layers->push_back(torch::nn::Conv2d(torch::nn::Conv2dOptions(prev, width, 1)));
        prev = width;
    }
    register_module("layers", m_layers);
}

torch::Tensor MlpHeadImpl::forward(const torch::Tensor& input) {
    const bool flat = input.dim() == 2;
    auto x = flat ? input.unsqueeze(-1).unsqueeze(-1) : input;
    const std::size_t n = m_layers->size();
    for (std::size_t i = 0; i < n; ++i) {
        x = m_layers[i]->as<torch::nn::Conv2d>()->forward(x);
        if (i + 1 < n) x = torch::relu(x);
    }
    return flat ? x.flatten(1) : x;
}

}  // namespace sam::nn
