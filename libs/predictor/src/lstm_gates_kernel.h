#pragma once
// The conv-LSTM's gate chain in one pass (conv_lstm.h; docs/design.md,
// "Speed"): raw pointers only, so that lstm_gates_avx2.cc, compiled for AVX2,
// includes nothing from ATen.
#include <cstdint>

namespace vmpc::predictor::detail {

struct LstmGatesArgs {
  const float* gates = nullptr;  ///< [N, P, 4·hidden] channels-last pre-activations (i, f, o, u), P = H·W
  const float* cell = nullptr;   ///< [N, P, hidden] channels-last; nullptr: the zero state
  const float* gamma = nullptr;  ///< [4·hidden] the layer norm's scale; nullptr: no layer norm
  const float* beta = nullptr;   ///< [4·hidden] its shift
  float* hidden_out = nullptr;   ///< [N, P, hidden] written
  float* cell_out = nullptr;     ///< [N, P, hidden] written
  int64_t pixels = 0, hidden = 0;
  double eps = 1e-5;
};

/// Samples [n_begin, n_end): the layer norm over each sample's gates (one
/// group), then c' = σ(f + 1)·c + σ(i)·tanh(u), h' = σ(o)·tanh(c'). hidden a
/// multiple of 8; a CPU with AVX2 and FMA.
void LstmGatesAvx2(const LstmGatesArgs& args, int64_t n_begin, int64_t n_end);

}  // namespace vmpc::predictor::detail
