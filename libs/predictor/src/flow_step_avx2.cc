// The flow transform's per-pixel chain in one pass (flow_step.h), for CPUs
// with AVX2 and FMA.  Compiled with -mavx2 -mfma -ffp-contract=off and
// nothing from ATen included: the rest of the program may run where AVX2 is
// missing, and flow_step.cc only calls in here after asking the CPU.
//
// Every rounding is the one ATen's kernels make on the same data (Debian's
// LibTorch 1.13, its AVX2 kernels, found by comparing bit for bit): the
// bilinear up-sampling (along the width, then the height, each `t0 · w0 +
// t1 · w1` as fma(t0, w0, t1 · w1)), the softmax over the masks (max, Sleef's
// exp, sum, divide), the sampling grid ((p + F) · s − 1, then (g + 1) · (W −
// 1) / 2, clamped), grid_sample's bilinear weights and its sum of the four
// taps (nw · a, then three fused multiply-adds), and the compositing (first ·
// m, then addcmul: one fused multiply-add per candidate).  So the fused path
// gives the unfused path's numbers where ATen runs those kernels, and differs
// by float rounding elsewhere; flow_step_test.cc compares the two.
#include <immintrin.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "flow_step_kernel.h"

extern "C" __m256 Sleef_expf8_u10(__m256);  // libsleef, what ATen's Vectorized<float>::exp calls

namespace vmpc::predictor::detail {
namespace {

struct Linear {  // one output coordinate of the bilinear up-sampling
  int64_t i0, i1;
  float w0, w1;
};

// ATen's area_pixel_compute_source_index + compute_indices_weights_linear
// (align_corners = false, sizes given, no scale)
std::vector<Linear> UpsampleWeights(int64_t in, int64_t out) {
  std::vector<Linear> r(static_cast<size_t>(out));
  const float scale = static_cast<float>(in) / static_cast<float>(out);
  for (int64_t d = 0; d < out; ++d) {
    float src = scale * (static_cast<float>(d) + 0.5f) - 0.5f;
    if (src < 0) src = 0;
    const auto i0 = static_cast<int64_t>(src);
    const float lambda = std::min(std::max(src - static_cast<float>(i0), 0.0f), 1.0f);
    r[static_cast<size_t>(d)] = {i0, i0 + (i0 < in - 1 ? 1 : 0), 1.0f - lambda, lambda};
  }
  return r;
}

}  // namespace

void FlowStepAvx2(const FlowStepArgs& a, int64_t n_begin, int64_t n_end) {
  const int64_t C = a.channels, H = a.height, W = a.width, h = a.half_height, w = a.half_width;
  const int64_t M = a.num_masks, nf = a.num_flows, CH = M + 4 * nf, HW = H * W;
  const auto up_y = UpsampleWeights(h, H), up_x = UpsampleWeights(w, W);
  // the width's up-sampling by blocks of 8 outputs whose inputs lie within 8
  // consecutive ones (2x: always, once the row holds 8); else one at a time
  struct Block {
    int64_t base;
    __m256i i0, i1;
    __m256 w0, w1;
  };
  std::vector<Block> blocks;
  for (int64_t x = 0; w >= 8 && x < W; x += 8) {
    const int64_t lo = std::min(up_x[static_cast<size_t>(x)].i0, w - 8);
    alignas(32) int32_t i0[8], i1[8];
    alignas(32) float w0[8], w1[8];
    bool fits = true;
    for (int l = 0; l < 8; ++l) {
      const Linear& u = up_x[static_cast<size_t>(x + l)];
      fits = fits && u.i0 >= lo && u.i1 < lo + 8;
      i0[l] = static_cast<int32_t>(u.i0 - lo), i1[l] = static_cast<int32_t>(u.i1 - lo), w0[l] = u.w0, w1[l] = u.w1;
    }
    if (!fits) {
      blocks.clear();
      break;
    }
    blocks.push_back({lo, _mm256_load_si256(reinterpret_cast<const __m256i*>(i0)),
                      _mm256_load_si256(reinterpret_cast<const __m256i*>(i1)), _mm256_load_ps(w0), _mm256_load_ps(w1)});
  }
  std::vector<float> hx(static_cast<size_t>(CH * h * W));  // the heads up-sampled along the width
  std::vector<float> up(static_cast<size_t>(CH * W));      // one full-resolution row of the heads
  const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
  const __m256 sx = _mm256_set1_ps(static_cast<float>(2.0 / static_cast<double>(std::max<int64_t>(W - 1, 1))));
  const __m256 sy = _mm256_set1_ps(static_cast<float>(2.0 / static_cast<double>(std::max<int64_t>(H - 1, 1))));
  const __m256 ux = _mm256_set1_ps(static_cast<float>(W - 1) / 2), uy = _mm256_set1_ps(static_cast<float>(H - 1) / 2);
  const __m256 max_x = _mm256_set1_ps(static_cast<float>(W - 1)), max_y = _mm256_set1_ps(static_cast<float>(H - 1));
  const __m256i iW = _mm256_set1_epi32(static_cast<int>(W)), iH = _mm256_set1_epi32(static_cast<int>(H));
  const __m256i ione = _mm256_set1_epi32(1), all = _mm256_set1_epi32(-1);
  const __m256 lane = _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7);
  __m256 mask[kMaxFlowStepMasks], acc[kMaxFlowStepChannels];
  // up to 4 channels: the sources interleaved (a pixel's channels side by side,
  // padded to 4, one zero row below) so that the taps are loads, not gathers
  const bool interleaved = C <= 4;
  std::vector<float> cur_i, prev_i;
  if (interleaved) cur_i.assign(static_cast<size_t>(4 * ((H + 1) * W + 1)), 0.0f), prev_i = cur_i;
  __m128 pix[8] = {};

  for (int64_t n = n_begin; n < n_end; ++n) {
    const float* heads = a.heads + n * CH * h * w;
    const float* first = a.first + n * C * HW;
    const float* cur = a.cur + n * C * HW;
    const float* prev = a.prev + n * C * HW;
    float* out = a.out + n * C * HW;
    if (interleaved)
      for (int64_t c = 0; c < C; ++c)
        for (int64_t q = 0; q < HW; ++q) {
          cur_i[static_cast<size_t>(4 * q + c)] = cur[c * HW + q];
          prev_i[static_cast<size_t>(4 * q + c)] = prev[c * HW + q];
        }
    for (int64_t c = 0; c < CH; ++c)
      for (int64_t yy = 0; yy < h; ++yy) {
        const float* row = heads + (c * h + yy) * w;
        float* dst = hx.data() + (c * h + yy) * W;
        if (blocks.empty()) {
          for (int64_t x = 0; x < W; ++x) {
            const Linear& l = up_x[static_cast<size_t>(x)];
            dst[x] = __builtin_fmaf(row[l.i0], l.w0, row[l.i1] * l.w1);
          }
          continue;
        }
        for (size_t b = 0; b < blocks.size(); ++b) {  // 8 outputs from one load of 8 inputs, permuted
          const Block& k = blocks[b];
          const __m256 in = _mm256_loadu_ps(row + k.base);
          _mm256_storeu_ps(dst + 8 * static_cast<int64_t>(b),
                           _mm256_fmadd_ps(_mm256_permutevar8x32_ps(in, k.i0), k.w0,
                                           _mm256_mul_ps(_mm256_permutevar8x32_ps(in, k.i1), k.w1)));
        }
      }
    for (int64_t i = 0; i < H; ++i) {
      const Linear& ly = up_y[static_cast<size_t>(i)];
      const __m256 wy0 = _mm256_set1_ps(ly.w0), wy1 = _mm256_set1_ps(ly.w1);
      for (int64_t c = 0; c < CH; ++c) {
        const float* r0 = hx.data() + (c * h + ly.i0) * W;
        const float* r1 = hx.data() + (c * h + ly.i1) * W;
        for (int64_t x = 0; x < W; x += 8)
          _mm256_storeu_ps(up.data() + c * W + x,
                           _mm256_fmadd_ps(_mm256_loadu_ps(r0 + x), wy0, _mm256_mul_ps(_mm256_loadu_ps(r1 + x), wy1)));
      }
      const __m256 py = _mm256_set1_ps(static_cast<float>(i));
      for (int64_t x = 0; x < W; x += 8) {
        const int64_t at = i * W + x;
        // the masks: softmax over the M logits
        __m256 mx = _mm256_loadu_ps(up.data() + x);
        for (int64_t m = 1; m < M; ++m) mx = _mm256_max_ps(mx, _mm256_loadu_ps(up.data() + m * W + x));
        __m256 sum = zero;
        for (int64_t m = 0; m < M; ++m) {
          mask[m] = Sleef_expf8_u10(_mm256_sub_ps(_mm256_loadu_ps(up.data() + m * W + x), mx));
          sum = _mm256_add_ps(sum, mask[m]);
        }
        for (int64_t m = 0; m < M; ++m) mask[m] = _mm256_div_ps(mask[m], sum);
        // the backgrounds: the first frame, then the current one
        for (int64_t c = 0; c < C; ++c)
          acc[c] = _mm256_fmadd_ps(_mm256_loadu_ps(cur + c * HW + at), mask[M - 1],
                                   _mm256_mul_ps(_mm256_loadu_ps(first + c * HW + at), mask[M - 2]));
        // candidate j·nf + f: source j (0 = the current frame, 1 = the one before) moved by flow f
        const __m256 px = _mm256_add_ps(_mm256_set1_ps(static_cast<float>(x)), lane);
        if (interleaved) {  // the backgrounds' sums, one pixel's channels to a register
          alignas(32) float planar[4][8] = {};
          for (int64_t c = 0; c < C; ++c) _mm256_store_ps(planar[c], acc[c]);
          for (int l = 0; l < 8; ++l) pix[l] = _mm_setr_ps(planar[0][l], planar[1][l], planar[2][l], planar[3][l]);
        }
        for (int64_t k = 0; k < 2 * nf; ++k) {
          const float* src = k < nf ? cur : prev;
          const __m256 dx = _mm256_loadu_ps(up.data() + (M + 2 * k) * W + x);
          const __m256 dy = _mm256_loadu_ps(up.data() + (M + 2 * k + 1) * W + x);
          const __m256 gx = _mm256_sub_ps(_mm256_mul_ps(_mm256_add_ps(px, dx), sx), one);
          const __m256 gy = _mm256_sub_ps(_mm256_mul_ps(_mm256_add_ps(py, dy), sy), one);
          const __m256 cx = _mm256_min_ps(_mm256_max_ps(_mm256_mul_ps(_mm256_add_ps(gx, one), ux), zero), max_x);
          const __m256 cy = _mm256_min_ps(_mm256_max_ps(_mm256_mul_ps(_mm256_add_ps(gy, one), uy), zero), max_y);
          const __m256 fx = _mm256_floor_ps(cx), fy = _mm256_floor_ps(cy);
          const __m256 we = _mm256_sub_ps(cx, fx), ee = _mm256_sub_ps(one, we);
          const __m256 nn = _mm256_sub_ps(cy, fy), ss = _mm256_sub_ps(one, nn);
          const __m256 nw = _mm256_mul_ps(ss, ee), ne = _mm256_mul_ps(ss, we);
          const __m256 sw = _mm256_mul_ps(nn, ee), se = _mm256_mul_ps(nn, we);
          const __m256i ix = _mm256_cvttps_epi32(fx), iy = _mm256_cvttps_epi32(fy);
          const __m256i o_nw = _mm256_add_epi32(_mm256_mullo_epi32(iy, iW), ix);
          const __m256 mk = mask[k];
          if (interleaved) {
            // the four taps of one pixel in two loads: (nw, ne) and (sw, se), four
            // channels each; a tap past the border reads the zero padding or the
            // next row's first pixel, with weight 0 either way (the coordinates
            // are clamped), as grid_sample's masked gathers read 0
            alignas(32) float w_nw[8], w_ne[8], w_sw[8], w_se[8], w_m[8];
            alignas(32) int32_t off[8];
            _mm256_store_ps(w_nw, nw);
            _mm256_store_ps(w_ne, ne);
            _mm256_store_ps(w_sw, sw);
            _mm256_store_ps(w_se, se);
            _mm256_store_ps(w_m, mk);
            _mm256_store_si256(reinterpret_cast<__m256i*>(off), o_nw);
            const float* base = k < nf ? cur_i.data() : prev_i.data();
            for (int l = 0; l < 8; ++l) {
              const float* t = base + 4 * static_cast<int64_t>(off[l]);
              const __m256 north = _mm256_loadu_ps(t), south = _mm256_loadu_ps(t + 4 * W);
              __m128 v = _mm_fmadd_ps(_mm256_extractf128_ps(north, 1), _mm_broadcast_ss(w_ne + l),
                                      _mm_mul_ps(_mm256_castps256_ps128(north), _mm_broadcast_ss(w_nw + l)));
              v = _mm_fmadd_ps(_mm256_castps256_ps128(south), _mm_broadcast_ss(w_sw + l), v);
              v = _mm_fmadd_ps(_mm256_extractf128_ps(south, 1), _mm_broadcast_ss(w_se + l), v);
              pix[l] = _mm_fmadd_ps(v, _mm_broadcast_ss(w_m + l), pix[l]);
            }
            continue;
          }
          const __m256i o_ne = _mm256_add_epi32(o_nw, ione);
          const __m256i o_sw = _mm256_add_epi32(o_nw, iW);
          const __m256i o_se = _mm256_add_epi32(o_sw, ione);
          const __m256i e_in = _mm256_cmpgt_epi32(iW, _mm256_add_epi32(ix, ione));
          const __m256i s_in = _mm256_cmpgt_epi32(iH, _mm256_add_epi32(iy, ione));
          const __m256 m_ne = _mm256_castsi256_ps(e_in), m_sw = _mm256_castsi256_ps(s_in);
          const __m256 m_se = _mm256_castsi256_ps(_mm256_and_si256(e_in, s_in));
          const __m256 m_nw = _mm256_castsi256_ps(all);
          for (int64_t c = 0; c < C; ++c) {
            const float* plane = src + c * HW;
            const __m256 v_nw = _mm256_mask_i32gather_ps(zero, plane, o_nw, m_nw, 4);
            const __m256 v_ne = _mm256_mask_i32gather_ps(zero, plane, o_ne, m_ne, 4);
            const __m256 v_sw = _mm256_mask_i32gather_ps(zero, plane, o_sw, m_sw, 4);
            const __m256 v_se = _mm256_mask_i32gather_ps(zero, plane, o_se, m_se, 4);
            // grid_sample's nw·a + ne·b + sw·c + se·d as ATen's AVX2 kernel rounds it
            __m256 s = _mm256_fmadd_ps(v_ne, ne, _mm256_mul_ps(v_nw, nw));
            s = _mm256_fmadd_ps(v_sw, sw, s);
            s = _mm256_fmadd_ps(v_se, se, s);
            acc[c] = _mm256_fmadd_ps(s, mk, acc[c]);  // addcmul_: one rounding
          }
        }
        if (interleaved) {
          alignas(32) float planar[8][4];
          for (int l = 0; l < 8; ++l) _mm_store_ps(planar[l], pix[l]);
          for (int64_t c = 0; c < C; ++c)
            acc[c] = _mm256_setr_ps(planar[0][c], planar[1][c], planar[2][c], planar[3][c], planar[4][c], planar[5][c],
                                    planar[6][c], planar[7][c]);
        }
        for (int64_t c = 0; c < C; ++c) _mm256_storeu_ps(out + c * HW + at, acc[c]);
      }
    }
  }
}

}  // namespace vmpc::predictor::detail
