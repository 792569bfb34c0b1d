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
#include "upsample_kernel.h"

extern "C" __m256 Sleef_expf8_u10(__m256);  // libsleef, what ATen's Vectorized<float>::exp calls

namespace vmpc::predictor::detail {
namespace {

// the heads' ×2 up-sampling: along the width for all rows, then one
// full-resolution row at a time along the height
class Upsampler {
 public:
  Upsampler(int64_t h, int64_t w, int64_t H, int64_t W)
      : h_(h), w_(w), W_(W), up_y_(UpsampleWeights(h, H)), up_x_(UpsampleWeights(w, W)) {
    // the width by blocks of 8 outputs whose inputs lie within 8 consecutive
    // ones (2x: always, once the row holds 8); else one at a time
    for (int64_t x = 0; w >= 8 && x < W; x += 8) {
      const int64_t lo = std::min(up_x_[static_cast<size_t>(x)].i0, w - 8);
      alignas(32) int32_t i0[8], i1[8];
      alignas(32) float w0[8], w1[8];
      bool fits = true;
      for (int l = 0; l < 8; ++l) {
        const Linear& u = up_x_[static_cast<size_t>(x + l)];
        fits = fits && u.i0 >= lo && u.i1 < lo + 8;
        i0[l] = static_cast<int32_t>(u.i0 - lo), i1[l] = static_cast<int32_t>(u.i1 - lo), w0[l] = u.w0, w1[l] = u.w1;
      }
      if (!fits) {
        blocks_.clear();
        break;
      }
      blocks_.push_back({lo, _mm256_load_si256(reinterpret_cast<const __m256i*>(i0)),
                         _mm256_load_si256(reinterpret_cast<const __m256i*>(i1)), _mm256_load_ps(w0),
                         _mm256_load_ps(w1)});
    }
  }

  const Linear& Y(int64_t i) const { return up_y_[static_cast<size_t>(i)]; }
  const Linear& X(int64_t x) const { return up_x_[static_cast<size_t>(x)]; }

  /// [CH, h, w] -> [CH, h, W]
  void Width(const float* heads, float* hx, int64_t CH) const {
    for (int64_t c = 0; c < CH; ++c)
      for (int64_t yy = 0; yy < h_; ++yy) {
        const float* row = heads + (c * h_ + yy) * w_;
        float* dst = hx + (c * h_ + yy) * W_;
        if (blocks_.empty()) {
          for (int64_t x = 0; x < W_; ++x) {
            const Linear& l = X(x);
            dst[x] = __builtin_fmaf(row[l.i0], l.w0, row[l.i1] * l.w1);
          }
          continue;
        }
        for (size_t b = 0; b < blocks_.size(); ++b) {  // 8 outputs from one load of 8 inputs, permuted
          const Block& k = blocks_[b];
          const __m256 in = _mm256_loadu_ps(row + k.base);
          _mm256_storeu_ps(dst + 8 * static_cast<int64_t>(b),
                           _mm256_fmadd_ps(_mm256_permutevar8x32_ps(in, k.i0), k.w0,
                                           _mm256_mul_ps(_mm256_permutevar8x32_ps(in, k.i1), k.w1)));
        }
      }
  }

  /// full-resolution row i of every channel from Width's output: [CH, W]
  void Row(const float* hx, int64_t i, float* up, int64_t CH) const {
    const Linear& ly = Y(i);
    const __m256 wy0 = _mm256_set1_ps(ly.w0), wy1 = _mm256_set1_ps(ly.w1);
    for (int64_t c = 0; c < CH; ++c) {
      const float* r0 = hx + (c * h_ + ly.i0) * W_;
      const float* r1 = hx + (c * h_ + ly.i1) * W_;
      for (int64_t x = 0; x < W_; x += 8)
        _mm256_storeu_ps(up + c * W_ + x,
                         _mm256_fmadd_ps(_mm256_loadu_ps(r0 + x), wy0, _mm256_mul_ps(_mm256_loadu_ps(r1 + x), wy1)));
    }
  }

 private:
  struct Block {
    int64_t base;
    __m256i i0, i1;
    __m256 w0, w1;
  };
  int64_t h_, w_, W_;
  std::vector<Linear> up_y_, up_x_;
  std::vector<Block> blocks_;
};

// row i of a full-resolution residual [CH, H, W] added to one up-sampled row [CH, W]
inline void AddRow(const float* residual, int64_t i, int64_t H, int64_t W, int64_t CH, float* up) {
  for (int64_t c = 0; c < CH; ++c) {
    const float* r = residual + (c * H + i) * W;
    float* u = up + c * W;
    for (int64_t x = 0; x < W; x += 8)
      _mm256_storeu_ps(u + x, _mm256_add_ps(_mm256_loadu_ps(u + x), _mm256_loadu_ps(r + x)));
  }
}

// the softmax over the M logits of 8 pixels (row `up` [M.., W] at x)
inline void Softmax(const float* up, int64_t W, int64_t x, int64_t M, __m256* mask) {
  __m256 mx = _mm256_loadu_ps(up + x);
  for (int64_t m = 1; m < M; ++m) mx = _mm256_max_ps(mx, _mm256_loadu_ps(up + m * W + x));
  __m256 sum = _mm256_setzero_ps();
  for (int64_t m = 0; m < M; ++m) {
    mask[m] = Sleef_expf8_u10(_mm256_sub_ps(_mm256_loadu_ps(up + m * W + x), mx));
    sum = _mm256_add_ps(sum, mask[m]);
  }
  for (int64_t m = 0; m < M; ++m) mask[m] = _mm256_div_ps(mask[m], sum);
}

// the sampling grid's constants for an H × W frame
struct Grid {
  Grid(int64_t H, int64_t W)
      : sx(_mm256_set1_ps(static_cast<float>(2.0 / static_cast<double>(std::max<int64_t>(W - 1, 1))))),
        sy(_mm256_set1_ps(static_cast<float>(2.0 / static_cast<double>(std::max<int64_t>(H - 1, 1))))),
        ux(_mm256_set1_ps(static_cast<float>(W - 1) / 2)),
        uy(_mm256_set1_ps(static_cast<float>(H - 1) / 2)),
        max_x(_mm256_set1_ps(static_cast<float>(W - 1))),
        max_y(_mm256_set1_ps(static_cast<float>(H - 1))),
        iW(_mm256_set1_epi32(static_cast<int>(W))),
        iH(_mm256_set1_epi32(static_cast<int>(H))) {}
  const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
  const __m256 sx, sy, ux, uy, max_x, max_y;
  const __m256i iW, iH, ione = _mm256_set1_epi32(1), all = _mm256_set1_epi32(-1);
  const __m256 lane = _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7);
};

// one candidate's bilinear taps for 8 pixels (px, py) moved by (dx, dy): the
// grid ((p + F)·s − 1), unnormalised ((g + 1)·(W − 1)/2) and clamped to the
// border, the four weights and offsets, which taps lie inside the frame
struct Taps {
  __m256 bx, by, cx, cy;  // clamped below at 0, then also above
  __m256 we, ee, nn, ss, nw, ne, sw, se;
  __m256i o_nw, o_ne, o_sw, o_se, e_in, s_in, es_in;
};

inline Taps BilinearTaps(const Grid& g, __m256 px, __m256 py, __m256 dx, __m256 dy) {
  Taps t;
  const __m256 gx = _mm256_sub_ps(_mm256_mul_ps(_mm256_add_ps(px, dx), g.sx), g.one);
  const __m256 gy = _mm256_sub_ps(_mm256_mul_ps(_mm256_add_ps(py, dy), g.sy), g.one);
  t.bx = _mm256_max_ps(_mm256_mul_ps(_mm256_add_ps(gx, g.one), g.ux), g.zero);
  t.by = _mm256_max_ps(_mm256_mul_ps(_mm256_add_ps(gy, g.one), g.uy), g.zero);
  t.cx = _mm256_min_ps(t.bx, g.max_x), t.cy = _mm256_min_ps(t.by, g.max_y);
  const __m256 fx = _mm256_floor_ps(t.cx), fy = _mm256_floor_ps(t.cy);
  t.we = _mm256_sub_ps(t.cx, fx), t.ee = _mm256_sub_ps(g.one, t.we);
  t.nn = _mm256_sub_ps(t.cy, fy), t.ss = _mm256_sub_ps(g.one, t.nn);
  t.nw = _mm256_mul_ps(t.ss, t.ee), t.ne = _mm256_mul_ps(t.ss, t.we);
  t.sw = _mm256_mul_ps(t.nn, t.ee), t.se = _mm256_mul_ps(t.nn, t.we);
  const __m256i ix = _mm256_cvttps_epi32(fx), iy = _mm256_cvttps_epi32(fy);
  t.o_nw = _mm256_add_epi32(_mm256_mullo_epi32(iy, g.iW), ix);
  t.o_ne = _mm256_add_epi32(t.o_nw, g.ione);
  t.o_sw = _mm256_add_epi32(t.o_nw, g.iW);
  t.o_se = _mm256_add_epi32(t.o_sw, g.ione);
  t.e_in = _mm256_cmpgt_epi32(g.iW, _mm256_add_epi32(ix, g.ione));
  t.s_in = _mm256_cmpgt_epi32(g.iH, _mm256_add_epi32(iy, g.ione));
  t.es_in = _mm256_and_si256(t.e_in, t.s_in);
  return t;
}

// the four taps of one plane, 0 past the border (grid_sample's masked gathers)
inline void GatherTaps(const float* plane, const Taps& t, const Grid& g, __m256* v) {
  v[0] = _mm256_mask_i32gather_ps(g.zero, plane, t.o_nw, _mm256_castsi256_ps(g.all), 4);
  v[1] = _mm256_mask_i32gather_ps(g.zero, plane, t.o_ne, _mm256_castsi256_ps(t.e_in), 4);
  v[2] = _mm256_mask_i32gather_ps(g.zero, plane, t.o_sw, _mm256_castsi256_ps(t.s_in), 4);
  v[3] = _mm256_mask_i32gather_ps(g.zero, plane, t.o_se, _mm256_castsi256_ps(t.es_in), 4);
}

// grid_sample's nw·a + ne·b + sw·c + se·d as ATen's AVX2 kernel rounds it
inline __m256 Interpolate(const Taps& t, const __m256* v) {
  __m256 s = _mm256_fmadd_ps(v[1], t.ne, _mm256_mul_ps(v[0], t.nw));
  s = _mm256_fmadd_ps(v[2], t.sw, s);
  return _mm256_fmadd_ps(v[3], t.se, s);
}

// rows r[0..7] of an 8 × 8 block to its columns, in place
inline void Transpose8(__m256* r) {
  const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
  const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
  const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
  const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
  const __m256 u0 = _mm256_shuffle_ps(t0, t2, 0x44), u1 = _mm256_shuffle_ps(t0, t2, 0xEE);
  const __m256 u2 = _mm256_shuffle_ps(t1, t3, 0x44), u3 = _mm256_shuffle_ps(t1, t3, 0xEE);
  const __m256 u4 = _mm256_shuffle_ps(t4, t6, 0x44), u5 = _mm256_shuffle_ps(t4, t6, 0xEE);
  const __m256 u6 = _mm256_shuffle_ps(t5, t7, 0x44), u7 = _mm256_shuffle_ps(t5, t7, 0xEE);
  r[0] = _mm256_permute2f128_ps(u0, u4, 0x20), r[1] = _mm256_permute2f128_ps(u1, u5, 0x20);
  r[2] = _mm256_permute2f128_ps(u2, u6, 0x20), r[3] = _mm256_permute2f128_ps(u3, u7, 0x20);
  r[4] = _mm256_permute2f128_ps(u0, u4, 0x31), r[5] = _mm256_permute2f128_ps(u1, u5, 0x31);
  r[6] = _mm256_permute2f128_ps(u2, u6, 0x31), r[7] = _mm256_permute2f128_ps(u3, u7, 0x31);
}

// lane l of the result: the sum of v[l]'s eight lanes
inline __m256 HorizontalSums8(const __m256* v) {
  const __m256 b0 = _mm256_hadd_ps(_mm256_hadd_ps(v[0], v[1]), _mm256_hadd_ps(v[2], v[3]));
  const __m256 b1 = _mm256_hadd_ps(_mm256_hadd_ps(v[4], v[5]), _mm256_hadd_ps(v[6], v[7]));
  return _mm256_add_ps(_mm256_permute2f128_ps(b0, b1, 0x20), _mm256_permute2f128_ps(b0, b1, 0x31));
}

}  // namespace

void FlowStepAvx2(const FlowStepArgs& a, int64_t n_begin, int64_t n_end) {
  const int64_t C = a.channels, H = a.height, W = a.width, h = a.half_height, w = a.half_width;
  const int64_t M = a.num_masks, nf = a.num_flows, CH = M + 4 * nf, HW = H * W;
  const Upsampler upsample(h, w, H, W);
  std::vector<float> hx(static_cast<size_t>(CH * h * W));  // the heads up-sampled along the width
  std::vector<float> up(static_cast<size_t>(CH * W));      // one full-resolution row of the heads
  const Grid grid(H, W);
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
    upsample.Width(heads, hx.data(), CH);
    const float* residual = a.residual ? a.residual + n * CH * HW : nullptr;
    for (int64_t i = 0; i < H; ++i) {
      upsample.Row(hx.data(), i, up.data(), CH);
      if (residual) AddRow(residual, i, H, W, CH, up.data());
      const __m256 py = _mm256_set1_ps(static_cast<float>(i));
      for (int64_t x = 0; x < W; x += 8) {
        const int64_t at = i * W + x;
        Softmax(up.data(), W, x, M, mask);
        // the backgrounds: the first frame, then the current one
        for (int64_t c = 0; c < C; ++c)
          acc[c] = _mm256_fmadd_ps(_mm256_loadu_ps(cur + c * HW + at), mask[M - 1],
                                   _mm256_mul_ps(_mm256_loadu_ps(first + c * HW + at), mask[M - 2]));
        // candidate j·nf + f: source j (0 = the current frame, 1 = the one before) moved by flow f
        const __m256 px = _mm256_add_ps(_mm256_set1_ps(static_cast<float>(x)), grid.lane);
        if (interleaved) {  // the backgrounds' sums, one pixel's channels to a register
          alignas(32) float planar[4][8] = {};
          for (int64_t c = 0; c < C; ++c) _mm256_store_ps(planar[c], acc[c]);
          for (int l = 0; l < 8; ++l) pix[l] = _mm_setr_ps(planar[0][l], planar[1][l], planar[2][l], planar[3][l]);
        }
        for (int64_t k = 0; k < 2 * nf; ++k) {
          const float* src = k < nf ? cur : prev;
          const Taps t = BilinearTaps(grid, px, py, _mm256_loadu_ps(up.data() + (M + 2 * k) * W + x),
                                      _mm256_loadu_ps(up.data() + (M + 2 * k + 1) * W + x));
          const __m256 mk = mask[k];
          if (interleaved) {
            // the four taps of one pixel in two loads: (nw, ne) and (sw, se), four
            // channels each; a tap past the border reads the zero padding or the
            // next row's first pixel, with weight 0 either way (the coordinates
            // are clamped), as grid_sample's masked gathers read 0
            alignas(32) float w_nw[8], w_ne[8], w_sw[8], w_se[8], w_m[8];
            alignas(32) int32_t off[8];
            _mm256_store_ps(w_nw, t.nw);
            _mm256_store_ps(w_ne, t.ne);
            _mm256_store_ps(w_sw, t.sw);
            _mm256_store_ps(w_se, t.se);
            _mm256_store_ps(w_m, mk);
            _mm256_store_si256(reinterpret_cast<__m256i*>(off), t.o_nw);
            const float* base = k < nf ? cur_i.data() : prev_i.data();
            for (int l = 0; l < 8; ++l) {
              const float* tap = base + 4 * static_cast<int64_t>(off[l]);
              const __m256 north = _mm256_loadu_ps(tap), south = _mm256_loadu_ps(tap + 4 * W);
              __m128 v = _mm_fmadd_ps(_mm256_extractf128_ps(north, 1), _mm_broadcast_ss(w_ne + l),
                                      _mm_mul_ps(_mm256_castps256_ps128(north), _mm_broadcast_ss(w_nw + l)));
              v = _mm_fmadd_ps(_mm256_castps256_ps128(south), _mm_broadcast_ss(w_sw + l), v);
              v = _mm_fmadd_ps(_mm256_extractf128_ps(south, 1), _mm_broadcast_ss(w_se + l), v);
              pix[l] = _mm_fmadd_ps(v, _mm_broadcast_ss(w_m + l), pix[l]);
            }
            continue;
          }
          for (int64_t c = 0; c < C; ++c) {
            __m256 v[4];
            GatherTaps(src + c * HW, t, grid, v);
            acc[c] = _mm256_fmadd_ps(Interpolate(t, v), mk, acc[c]);  // addcmul_: one rounding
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


// The backward, per 8 pixels of a full-resolution row, with G = dL/d(out):
//   d first = G · m[M-2], d cur += G · m[M-1] (+ the taps of candidates k < nf),
//   dm[k] = Σ_c G_c · candidate_k,c (the backgrounds' too), the softmax's
//   d logit_k = m_k · (dm_k − Σ_j m_j dm_j); per candidate the taps' gradients
//   scattered into d cur / d prev (weight · m_k · G) and the coordinates' ones
//   (grid_sample's, times (W − 1) / 2 · 2 / (W − 1) where not clamped) as the
//   flows' gradients; then the up-sampling's adjoint back to half resolution.
void FlowStepBackwardAvx2(const FlowStepArgs& a, const FlowStepGrads& g, int64_t n_begin, int64_t n_end) {
  const int64_t C = a.channels, H = a.height, W = a.width, h = a.half_height, w = a.half_width;
  const int64_t M = a.num_masks, nf = a.num_flows, CH = M + 4 * nf, HW = H * W;
  const Upsampler upsample(h, w, H, W);
  std::vector<float> hx(static_cast<size_t>(CH * h * W)), up(static_cast<size_t>(CH * W));
  std::vector<float> g_hx(static_cast<size_t>(CH * h * W)), g_up(static_cast<size_t>(CH * W));
  const Grid grid(H, W);
  const __m256 zero = grid.zero;
  const __m256i izero = _mm256_setzero_si256();
  __m256 mask[kMaxFlowStepMasks], dm[kMaxFlowStepMasks], go[kMaxFlowStepChannels];
  // up to 8 channels: the sources and their gradients interleaved (a pixel's
  // channels in one register, padded to 8, one zero row below) so that a
  // tap is one load and its gradient one load-add-store, not 8 gathers and
  // 8 scalar adds
  const bool interleaved = C <= 8;
  const size_t pixels_i = static_cast<size_t>((H + 1) * W + 1);
  std::vector<float> cur_i, prev_i, g_cur_i, g_prev_i;
  if (interleaved) {
    cur_i.assign(8 * pixels_i, 0.0f);
    prev_i = g_cur_i = g_prev_i = cur_i;
  }
  __m256 g_lane[8], t_dm[8], t_gx[8], t_gy[8];

  for (int64_t n = n_begin; n < n_end; ++n) {
    const float* heads = a.heads + n * CH * h * w;
    const float* first = a.first + n * C * HW;
    const float* cur = a.cur + n * C * HW;
    const float* prev = a.prev + n * C * HW;
    const float* grad = g.out + n * C * HW;
    float* g_first = g.first ? g.first + n * C * HW : nullptr;
    float* g_cur = g.cur + n * C * HW;
    float* g_prev = g.prev + n * C * HW;
    if (interleaved) {
      for (int64_t c = 0; c < C; ++c)
        for (int64_t q = 0; q < HW; ++q) {
          cur_i[static_cast<size_t>(8 * q + c)] = cur[c * HW + q];
          prev_i[static_cast<size_t>(8 * q + c)] = prev[c * HW + q];
        }
      std::fill(g_cur_i.begin(), g_cur_i.end(), 0.0f);
      std::fill(g_prev_i.begin(), g_prev_i.end(), 0.0f);
    }
    std::fill(g_cur, g_cur + C * HW, 0.0f);
    std::fill(g_prev, g_prev + C * HW, 0.0f);
    std::fill(g_hx.begin(), g_hx.end(), 0.0f);
    upsample.Width(heads, hx.data(), CH);
    const float* residual = a.residual ? a.residual + n * CH * HW : nullptr;
    float* g_residual = residual ? g.residual + n * CH * HW : nullptr;
    for (int64_t i = 0; i < H; ++i) {
      upsample.Row(hx.data(), i, up.data(), CH);
      if (residual) AddRow(residual, i, H, W, CH, up.data());
      const __m256 py = _mm256_set1_ps(static_cast<float>(i));
      for (int64_t x = 0; x < W; x += 8) {
        const int64_t at = i * W + x;
        Softmax(up.data(), W, x, M, mask);
        __m256 d_first = zero, d_cur = zero;
        for (int64_t c = 0; c < C; ++c) {
          go[c] = _mm256_loadu_ps(grad + c * HW + at);
          d_first = _mm256_fmadd_ps(go[c], _mm256_loadu_ps(first + c * HW + at), d_first);
          d_cur = _mm256_fmadd_ps(go[c], _mm256_loadu_ps(cur + c * HW + at), d_cur);
          if (g_first) _mm256_storeu_ps(g_first + c * HW + at, _mm256_mul_ps(go[c], mask[M - 2]));
          float* gc = g_cur + c * HW + at;
          _mm256_storeu_ps(gc, _mm256_fmadd_ps(go[c], mask[M - 1], _mm256_loadu_ps(gc)));
        }
        dm[M - 2] = d_first;
        dm[M - 1] = d_cur;
        if (interleaved) {  // the gradient's channels of pixel l in g_lane[l]
          for (int64_t c = 0; c < 8; ++c) g_lane[c] = c < C ? go[c] : zero;
          Transpose8(g_lane);
        }
        const __m256 px = _mm256_add_ps(_mm256_set1_ps(static_cast<float>(x)), grid.lane);
        for (int64_t k = 0; k < 2 * nf; ++k) {
          const float* src = k < nf ? cur : prev;
          float* g_src = k < nf ? g_cur : g_prev;
          const Taps t = BilinearTaps(grid, px, py, _mm256_loadu_ps(up.data() + (M + 2 * k) * W + x),
                                      _mm256_loadu_ps(up.data() + (M + 2 * k + 1) * W + x));
          // grid_sample's border rule: a coordinate on or past the border passes no gradient
          const __m256i out_x =
              _mm256_or_si256(_mm256_cmpeq_epi32(_mm256_castps_si256(t.bx), izero),
                              _mm256_cmpeq_epi32(_mm256_castps_si256(t.cx), _mm256_castps_si256(grid.max_x)));
          const __m256i out_y =
              _mm256_or_si256(_mm256_cmpeq_epi32(_mm256_castps_si256(t.by), izero),
                              _mm256_cmpeq_epi32(_mm256_castps_si256(t.cy), _mm256_castps_si256(grid.max_y)));
          const __m256 mult_x = _mm256_andnot_ps(_mm256_castsi256_ps(out_x), grid.ux);
          const __m256 mult_y = _mm256_andnot_ps(_mm256_castsi256_ps(out_y), grid.uy);
          const __m256 nw = t.nw, ne = t.ne, sw = t.sw, se = t.se, ss = t.ss, nn = t.nn, ee = t.ee, we = t.we;
          if (interleaved) {
            alignas(32) float w_nw[8], w_ne[8], w_sw[8], w_se[8], w_m[8], w_ss[8], w_nn[8], w_ee[8], w_we[8];
            alignas(32) int32_t off[8];
            _mm256_store_ps(w_nw, nw), _mm256_store_ps(w_ne, ne), _mm256_store_ps(w_sw, sw), _mm256_store_ps(w_se, se);
            _mm256_store_ps(w_ss, ss), _mm256_store_ps(w_nn, nn), _mm256_store_ps(w_ee, ee), _mm256_store_ps(w_we, we);
            _mm256_store_ps(w_m, mask[k]);
            _mm256_store_si256(reinterpret_cast<__m256i*>(off), t.o_nw);
            const float* base = k < nf ? cur_i.data() : prev_i.data();
            float* g_base = k < nf ? g_cur_i.data() : g_prev_i.data();
            for (int l = 0; l < 8; ++l) {
              // the taps past the border have weight 0 and read (and add 0 to)
              // the zero row or the next row's first pixel
              const int64_t o = 8 * static_cast<int64_t>(off[l]);
              const __m256 v_nw = _mm256_loadu_ps(base + o), v_ne = _mm256_loadu_ps(base + o + 8);
              const __m256 v_sw = _mm256_loadu_ps(base + o + 8 * W), v_se = _mm256_loadu_ps(base + o + 8 * W + 8);
              const __m256 b_nw = _mm256_broadcast_ss(w_nw + l), b_ne = _mm256_broadcast_ss(w_ne + l);
              const __m256 b_sw = _mm256_broadcast_ss(w_sw + l), b_se = _mm256_broadcast_ss(w_se + l);
              __m256 sample = _mm256_fmadd_ps(v_ne, b_ne, _mm256_mul_ps(v_nw, b_nw));
              sample = _mm256_fmadd_ps(v_sw, b_sw, sample);
              sample = _mm256_fmadd_ps(v_se, b_se, sample);
              t_dm[l] = _mm256_mul_ps(g_lane[l], sample);
              const __m256 gs = _mm256_mul_ps(g_lane[l], _mm256_broadcast_ss(w_m + l));
              t_gx[l] = _mm256_mul_ps(gs, _mm256_fmadd_ps(_mm256_sub_ps(v_ne, v_nw), _mm256_broadcast_ss(w_ss + l),
                                                          _mm256_mul_ps(_mm256_sub_ps(v_se, v_sw),
                                                                        _mm256_broadcast_ss(w_nn + l))));
              t_gy[l] = _mm256_mul_ps(gs, _mm256_fmadd_ps(_mm256_sub_ps(v_sw, v_nw), _mm256_broadcast_ss(w_ee + l),
                                                          _mm256_mul_ps(_mm256_sub_ps(v_se, v_ne),
                                                                        _mm256_broadcast_ss(w_we + l))));
              float* g_tap = g_base + o;
              _mm256_storeu_ps(g_tap, _mm256_fmadd_ps(gs, b_nw, _mm256_loadu_ps(g_tap)));
              _mm256_storeu_ps(g_tap + 8, _mm256_fmadd_ps(gs, b_ne, _mm256_loadu_ps(g_tap + 8)));
              _mm256_storeu_ps(g_tap + 8 * W, _mm256_fmadd_ps(gs, b_sw, _mm256_loadu_ps(g_tap + 8 * W)));
              _mm256_storeu_ps(g_tap + 8 * W + 8, _mm256_fmadd_ps(gs, b_se, _mm256_loadu_ps(g_tap + 8 * W + 8)));
            }
            dm[k] = HorizontalSums8(t_dm);
            _mm256_storeu_ps(g_up.data() + (M + 2 * k) * W + x,
                             _mm256_mul_ps(_mm256_mul_ps(HorizontalSums8(t_gx), mult_x), grid.sx));
            _mm256_storeu_ps(g_up.data() + (M + 2 * k + 1) * W + x,
                             _mm256_mul_ps(_mm256_mul_ps(HorizontalSums8(t_gy), mult_y), grid.sy));
            continue;
          }
          alignas(32) int32_t off[4][8], in[4][8];
          alignas(32) float wt[4][8];
          _mm256_store_si256(reinterpret_cast<__m256i*>(off[0]), t.o_nw);
          _mm256_store_si256(reinterpret_cast<__m256i*>(off[1]), t.o_ne);
          _mm256_store_si256(reinterpret_cast<__m256i*>(off[2]), t.o_sw);
          _mm256_store_si256(reinterpret_cast<__m256i*>(off[3]), t.o_se);
          _mm256_store_si256(reinterpret_cast<__m256i*>(in[0]), grid.all);
          _mm256_store_si256(reinterpret_cast<__m256i*>(in[1]), t.e_in);
          _mm256_store_si256(reinterpret_cast<__m256i*>(in[2]), t.s_in);
          _mm256_store_si256(reinterpret_cast<__m256i*>(in[3]), t.es_in);
          __m256 dmk = zero, g_x = zero, g_y = zero;
          for (int64_t c = 0; c < C; ++c) {
            __m256 v[4];
            GatherTaps(src + c * HW, t, grid, v);
            const __m256 v_nw = v[0], v_ne = v[1], v_sw = v[2], v_se = v[3];
            dmk = _mm256_fmadd_ps(go[c], Interpolate(t, v), dmk);
            const __m256 gs = _mm256_mul_ps(go[c], mask[k]);  // dL / d candidate
            g_x = _mm256_fmadd_ps(_mm256_fmadd_ps(_mm256_sub_ps(v_ne, v_nw), ss, _mm256_mul_ps(_mm256_sub_ps(v_se, v_sw), nn)),
                                  gs, g_x);
            g_y = _mm256_fmadd_ps(_mm256_fmadd_ps(_mm256_sub_ps(v_sw, v_nw), ee, _mm256_mul_ps(_mm256_sub_ps(v_se, v_ne), we)),
                                  gs, g_y);
            _mm256_store_ps(wt[0], _mm256_mul_ps(gs, nw));
            _mm256_store_ps(wt[1], _mm256_mul_ps(gs, ne));
            _mm256_store_ps(wt[2], _mm256_mul_ps(gs, sw));
            _mm256_store_ps(wt[3], _mm256_mul_ps(gs, se));
            float* g_plane = g_src + c * HW;
            for (int q = 0; q < 4; ++q)
              for (int l = 0; l < 8; ++l)
                if (in[q][l]) g_plane[off[q][l]] += wt[q][l];
          }
          dm[k] = dmk;
          _mm256_storeu_ps(g_up.data() + (M + 2 * k) * W + x, _mm256_mul_ps(_mm256_mul_ps(g_x, mult_x), grid.sx));
          _mm256_storeu_ps(g_up.data() + (M + 2 * k + 1) * W + x, _mm256_mul_ps(_mm256_mul_ps(g_y, mult_y), grid.sy));
        }
        __m256 dot = zero;
        for (int64_t m = 0; m < M; ++m) dot = _mm256_fmadd_ps(mask[m], dm[m], dot);
        for (int64_t m = 0; m < M; ++m)
          _mm256_storeu_ps(g_up.data() + m * W + x, _mm256_mul_ps(mask[m], _mm256_sub_ps(dm[m], dot)));
      }
      // the residual's gradient is the up-sampled heads' own
      if (g_residual)
        for (int64_t c = 0; c < CH; ++c) std::copy_n(g_up.data() + c * W, W, g_residual + (c * H + i) * W);
      // the height's up-sampling, adjoint
      const Linear& ly = upsample.Y(i);
      const __m256 wy0 = _mm256_set1_ps(ly.w0), wy1 = _mm256_set1_ps(ly.w1);
      for (int64_t c = 0; c < CH; ++c) {
        float* r0 = g_hx.data() + (c * h + ly.i0) * W;
        float* r1 = g_hx.data() + (c * h + ly.i1) * W;
        const float* src = g_up.data() + c * W;
        for (int64_t x = 0; x < W; x += 8) {
          const __m256 v = _mm256_loadu_ps(src + x);
          _mm256_storeu_ps(r0 + x, _mm256_fmadd_ps(v, wy0, _mm256_loadu_ps(r0 + x)));
          _mm256_storeu_ps(r1 + x, _mm256_fmadd_ps(v, wy1, _mm256_loadu_ps(r1 + x)));
        }
      }
    }
    if (interleaved)  // the taps' gradients back to planes
      for (int64_t c = 0; c < C; ++c)
        for (int64_t q = 0; q < HW; ++q) {
          g_cur[c * HW + q] += g_cur_i[static_cast<size_t>(8 * q + c)];
          g_prev[c * HW + q] += g_prev_i[static_cast<size_t>(8 * q + c)];
        }
    // the width's, adjoint
    float* g_heads = g.heads + n * CH * h * w;
    std::fill(g_heads, g_heads + CH * h * w, 0.0f);
    for (int64_t r = 0; r < CH * h; ++r) {
      const float* src = g_hx.data() + r * W;
      float* dst = g_heads + r * w;
      for (int64_t x = 0; x < W; ++x) {
        const Linear& l = upsample.X(x);
        dst[l.i0] += l.w0 * src[x];
        dst[l.i1] += l.w1 * src[x];
      }
    }
  }
}

}  // namespace vmpc::predictor::detail
