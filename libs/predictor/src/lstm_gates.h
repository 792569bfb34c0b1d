#pragma once
// The conv-LSTM's gate chain in one pass (lstm_gates_kernel.h), where it
// applies: conv_lstm.cc calls it.
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <optional>
#include <utility>

namespace vmpc::predictor::detail {

/// (h', c') from the gates' pre-activations g [N, 4·hidden, H, W] and the cell
/// c (nullptr: zeros), with the layer norm's γ and β (nullptr: none), where
/// the fused kernel computes it: a build and CPU with it, no gradient wanted,
/// float32 CPU tensors, g channels-last, hidden a multiple of 8. nullopt
/// elsewhere (ATen's chain computes it). h' and c' come channels-last.
std::optional<std::pair<at::Tensor, at::Tensor>> FusedLstmGates(const at::Tensor& g, const at::Tensor* c,
                                                                const at::Tensor* gamma, const at::Tensor* beta,
                                                                double eps, int64_t hidden);

}  // namespace vmpc::predictor::detail
