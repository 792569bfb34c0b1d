#pragma once
/// Function-preserving growth of a trained video predictor (Net2WiderNet,
/// Chen et al. 2016; docs/design.md, "Growing the predictor"): a network with
/// wider levels, larger kernels or inputs and modules added, that predicts what the
/// trained one predicts before its first step of training.
///
///   VideoPredictorOptions wide = small->options;
///   wide.encoder_widths({16, 32, 64}).decoder_widths({32, 16});
///   VideoPredictor grown = GrowPredictor(small, wide, GrowOptions());
///
/// - Wider: every new channel copies an old one (channel j of a level of old
///   width w is old channel j mod w); a layer that reads a duplicated channel
///   splits that channel's weights among its copies, with shares that sum to
///   one but differ by up to ±split_noise (so the copies' gradients differ and
///   they do not stay copies). A conv-LSTM level must grow by a whole multiple:
///   its layer norm then sees every value the same number of times, so its
///   mean and variance are unchanged.
/// - Larger kernels: the old kernel at the centre of a zero one (same padding rule).
/// - A latent (nz 0 -> n): its inputs to the bottleneck start at zero weight;
///   the inference network and the learned prior start as a new network would.
/// - Added conv-LSTMs (model.encoder_added_lstm / decoder_added_lstm 0 -> 1):
///   a new cell on a level's output, added through a per-channel scale that
///   starts at zero (ReZero, Bachlechner et al. 2020), so it adds nothing
///   until training moves the scale.
/// - A full-resolution head (model.full_res_head 0 -> n): its output layer
///   starts at zero, so the heads are the up-sampled half-resolution ones
///   until training moves it.
/// - The condition at every level (model.condition_all_levels false -> true):
///   the levels' new action, state, camera and latent inputs start at zero weight.
/// - The previous frame as an input (model.previous_frame_input false -> true):
///   the first convolution's three new input channels start at zero weight.
/// Everything else (transform, levels, which levels are conv-LSTMs, cameras,
/// image size) must be equal.
#include <cstdint>
#include <string>

#include "vmpc/predictor/video_predictor.h"

namespace vmpc::predictor {

struct GrowOptions {
  /// how unequal the shares of a duplicated channel's weights are (0 = equal halves)
  double split_noise = 0.1;
  std::uint64_t seed = 0;
};

/// Checks that a network with options `to` can be grown from one with `from`.
/// @throws vmpc::Error naming the key (model.*) and `where`, saying what growth allows.
void CheckGrowth(const VideoPredictorOptions& from, const VideoPredictorOptions& to, const std::string& where);

/// A new network with options `to` whose outputs equal `source`'s (to float
/// rounding) on every input. New modules (the latent's) are initialised from
/// the seed. @throws vmpc::Error as CheckGrowth.
VideoPredictor GrowPredictor(VideoPredictor& source, const VideoPredictorOptions& to, const GrowOptions& options = {});

}  // namespace vmpc::predictor
