// The conv-LSTM's gate chain in one pass (lstm_gates_kernel.h), for CPUs with
// AVX2 and FMA. Compiled with -mavx2 -mfma -ffp-contract=off and nothing from
// ATen included (as flow_step_avx2.cc). The roundings follow ATen's unfused
// chain where it is cheap to: σ(x) = 1 / (1 + exp(-x)) and tanh with Sleef's
// functions (what Vectorized<float> calls), each product and sum rounded on
// its own; the layer norm's statistics are accumulated in double (ATen's
// order differs: float rounding, conv_lstm_test.cc compares the two).
#include <immintrin.h>

#include <cmath>
#include <vector>

#include "lstm_gates_kernel.h"

extern "C" __m256 Sleef_expf8_u10(__m256);
extern "C" __m256 Sleef_tanhf8_u10(__m256);

namespace vmpc::predictor::detail {
namespace {

inline __m256 Sigmoid(__m256 x) {
  const __m256 one = _mm256_set1_ps(1.0f);
  return _mm256_div_ps(one, _mm256_add_ps(one, Sleef_expf8_u10(_mm256_sub_ps(_mm256_setzero_ps(), x))));
}

// the sum of the 8 lanes, in double
inline double Sum(__m256 v) {
  const __m256d lo = _mm256_cvtps_pd(_mm256_castps256_ps128(v)), hi = _mm256_cvtps_pd(_mm256_extractf128_ps(v, 1));
  alignas(32) double d[4];
  _mm256_store_pd(d, _mm256_add_pd(lo, hi));
  return (d[0] + d[1]) + (d[2] + d[3]);
}

}  // namespace

void LstmGatesAvx2(const LstmGatesArgs& a, int64_t n_begin, int64_t n_end) {
  const int64_t P = a.pixels, h = a.hidden, G = 4 * h;
  std::vector<float> scale(static_cast<size_t>(G), 1.0f), shift(static_cast<size_t>(G), 0.0f);
  const __m256 one = _mm256_set1_ps(1.0f);
  for (int64_t n = n_begin; n < n_end; ++n) {
    const float* g = a.gates + n * P * G;
    if (a.gamma) {
      // the layer norm's mean and variance over the sample's P·4h values
      double sum = 0, sq = 0;
      for (int64_t p = 0; p < P; ++p) {
        __m256 s = _mm256_setzero_ps(), q = _mm256_setzero_ps();
        for (int64_t k = 0; k < G; k += 8) {
          const __m256 v = _mm256_loadu_ps(g + p * G + k);
          s = _mm256_add_ps(s, v);
          q = _mm256_add_ps(q, _mm256_mul_ps(v, v));
        }
        sum += Sum(s);
        sq += Sum(q);
      }
      const double count = static_cast<double>(P * G), mean = sum / count;
      const double var = std::max(sq / count - mean * mean, 0.0), rstd = 1.0 / std::sqrt(var + a.eps);
      // normalised and scaled in one multiply-add per value: g·(rstd·γ) + (β − mean·rstd·γ)
      for (int64_t k = 0; k < G; ++k) {
        scale[static_cast<size_t>(k)] = static_cast<float>(rstd * a.gamma[k]);
        shift[static_cast<size_t>(k)] = static_cast<float>(a.beta[k] - mean * rstd * a.gamma[k]);
      }
    }
    const float* c = a.cell ? a.cell + n * P * h : nullptr;
    float* ho = a.hidden_out + n * P * h;
    float* co = a.cell_out + n * P * h;
    for (int64_t p = 0; p < P; ++p) {
      const float* gp = g + p * G;
      for (int64_t k = 0; k < h; k += 8) {
        auto norm = [&](int64_t part) {
          const int64_t j = part * h + k;
          return _mm256_add_ps(_mm256_mul_ps(_mm256_loadu_ps(gp + j), _mm256_loadu_ps(scale.data() + j)),
                               _mm256_loadu_ps(shift.data() + j));
        };
        const __m256 i = Sigmoid(norm(0)), f = Sigmoid(_mm256_add_ps(norm(1), one)), o = Sigmoid(norm(2));
        const __m256 u = Sleef_tanhf8_u10(norm(3));
        const __m256 prev = c ? _mm256_loadu_ps(c + p * h + k) : _mm256_setzero_ps();
        const __m256 cn = _mm256_add_ps(_mm256_mul_ps(f, prev), _mm256_mul_ps(i, u));
        _mm256_storeu_ps(co + p * h + k, cn);
        _mm256_storeu_ps(ho + p * h + k, _mm256_mul_ps(o, Sleef_tanhf8_u10(cn)));
      }
    }
  }
}

}  // namespace vmpc::predictor::detail
