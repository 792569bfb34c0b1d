// The ×2 bilinear up-sampling and its backward (upsample_kernel.h), for CPUs
// with AVX2 and FMA. Compiled with -mavx2 -mfma -ffp-contract=off and nothing
// from ATen included (as flow_step_avx2.cc): every rounding is spelled out.
#include <vector>

#include "upsample_kernel.h"

namespace vmpc::predictor::detail {

void Upsample2xAvx2(const float* in, float* out, int64_t h, int64_t w, int64_t begin, int64_t end) {
  const int64_t H = 2 * h, W = 2 * w;
  const std::vector<Linear> ys = UpsampleWeights(h, H), xs = UpsampleWeights(w, W);
  std::vector<float> rows(static_cast<size_t>(h * W));  // each input row widened
  for (int64_t q = begin; q < end; ++q) {
    const float* plane = in + q * h * w;
    for (int64_t y = 0; y < h; ++y) {
      const float* r = plane + y * w;
      float* dst = rows.data() + y * W;
      for (int64_t x = 0; x < W; ++x) {
        const Linear& l = xs[static_cast<size_t>(x)];
        dst[x] = __builtin_fmaf(r[l.i0], l.w0, r[l.i1] * l.w1);
      }
    }
    float* o = out + q * H * W;
    for (int64_t y = 0; y < H; ++y) {
      const Linear& l = ys[static_cast<size_t>(y)];
      const float *a = rows.data() + l.i0 * W, *b = rows.data() + l.i1 * W;
      float* dst = o + y * W;
      for (int64_t x = 0; x < W; ++x) dst[x] = __builtin_fmaf(a[x], l.w0, b[x] * l.w1);  // vectorised
    }
  }
}

void Upsample2xBackwardAvx2(const float* grad, float* out, int64_t h, int64_t w, int64_t begin, int64_t end) {
  const int64_t H = 2 * h, W = 2 * w;
  const std::vector<Linear> ys = UpsampleWeights(h, H), xs = UpsampleWeights(w, W);
  for (int64_t q = begin; q < end; ++q) {
    const float* g = grad + q * H * W;
    float* o = out + q * h * w;
    std::fill(o, o + h * w, 0.0f);
    for (int64_t y = 0; y < H; ++y) {
      const Linear& ly = ys[static_cast<size_t>(y)];
      const float* gr = g + y * W;
      float *r0 = o + ly.i0 * w, *r1 = o + ly.i1 * w;
      if (r0 == r1) {  // the last row: both taps in one row, ATen's interleaved order
        for (int64_t x = 0; x < W; ++x) {
          const Linear& lx = xs[static_cast<size_t>(x)];
          const float v = gr[x];
          r0[lx.i0] = __builtin_fmaf(ly.w0 * lx.w0, v, r0[lx.i0]);
          r0[lx.i1] = __builtin_fmaf(ly.w0 * lx.w1, v, r0[lx.i1]);
          r0[lx.i0] = __builtin_fmaf(ly.w1 * lx.w0, v, r0[lx.i0]);
          r0[lx.i1] = __builtin_fmaf(ly.w1 * lx.w1, v, r0[lx.i1]);
        }
        continue;
      }
      // two rows that do not alias: each receives its updates in ATen's order
      for (const auto& [r, wy] : {std::pair<float*, float>{r0, ly.w0}, std::pair<float*, float>{r1, ly.w1}})
        for (int64_t x = 0; x < W; ++x) {
          const Linear& lx = xs[static_cast<size_t>(x)];
          const float v = gr[x];
          r[lx.i0] = __builtin_fmaf(wy * lx.w0, v, r[lx.i0]);
          r[lx.i1] = __builtin_fmaf(wy * lx.w1, v, r[lx.i1]);
        }
    }
  }
}

}  // namespace vmpc::predictor::detail
