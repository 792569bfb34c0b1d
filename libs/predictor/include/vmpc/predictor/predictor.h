#pragma once
/// The predictor interface (docs/design.md section 8).  The learned model and test
/// doubles (e.g. a known-dynamics predictor) implement it; the planner sees
/// only this.  No autograd at plan time.
///
/// Shapes: B batch (CEM samples), V cameras, K distributions per camera,
/// T horizon.
///   context       [B, 2, V, 3, H, W]  the last two real frames (at t = 0 the
///                                     one real frame twice); may be expanded
///                                     over B without copying
///   state         [B, 5]              the current state
///   actions       [B, T, 4]           the candidate actions
///   distributions [B, V, K, H, W]     pixel distributions at the current frame
///   -> frames [B, T, V, 3, H, W], distributions [B, T, V, K, H, W], states [B, T, 5]
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <string>
#include <vector>

namespace vmpc::predictor {

struct PredictorInput {
  at::Tensor context;
  at::Tensor state;
  at::Tensor actions;
  at::Tensor distributions;  ///< may be undefined: no distributions moved
  std::uint64_t seed = 0;    ///< latent samples
  /// false: the caller reads only distributions and states (the planner's cost),
  /// and PredictorOutput::frames may stay undefined — no [B, T, V, 3, H, W] copy.
  bool want_frames = true;
};

struct PredictorOutput {
  at::Tensor frames;
  at::Tensor distributions;
  at::Tensor states;
};

class Predictor {
 public:
  virtual ~Predictor() = default;
  virtual PredictorOutput Predict(const PredictorInput& input) = 0;
  virtual std::vector<std::string> camera_names() const = 0;
  virtual int image_height() const = 0;
  virtual int image_width() const = 0;
};

/// Checks the shapes of an input against the contract of docs/design.md section 8.
/// @throws vmpc::Error naming the tensor and the expected shape.
void ValidatePredictorInput(const PredictorInput& input, int V, int H, int W);

}  // namespace vmpc::predictor
