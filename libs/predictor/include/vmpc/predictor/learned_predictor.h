#pragma once
/// The trained video predictor behind the Predictor interface, and its run
/// folder: `model.pt` (weights) and `predictor.toml` (options, cameras,
/// image size, action bounds, normalisation statistics) — everything deploy
/// needs, checked against the robot before use.
///
///   auto p = LearnedPredictor::Load("runs/pred", torch::kCPU);
///   auto out = p->Predict(input);
#include <torch/types.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "vmpc/core/image.h"
#include "vmpc/dataset/index.h"
#include "vmpc/predictor/predictor.h"
#include "vmpc/predictor/video_predictor.h"

namespace vmpc::predictor {

struct PredictorRunInfo {
  std::vector<std::string> camera_names;
  int image_height = kStoredImageHeight;
  int image_width = kStoredImageWidth;
  std::array<float, 4> action_low{}, action_high{};
  dataset::NormStats stats;
};

/// The run folder's [data] and [normalization] tables (vmpc/config/fields.h).
template <class V>
void VisitFields(V& v, PredictorRunInfo& i) {
  v("data.camera_names", i.camera_names);
  v("data.image_height", i.image_height);
  v("data.image_width", i.image_width);
  v("data.action_low", i.action_low);
  v("data.action_high", i.action_high);
  v("normalization.action_mean", i.stats.action_mean);
  v("normalization.action_std", i.stats.action_std);
  v("normalization.state_mean", i.stats.state_mean);
  v("normalization.state_std", i.stats.state_std);
}

/// options + info as TOML, and back.  @throws vmpc::Error naming the file.
std::string PredictorRunToml(const VideoPredictorOptions& options, const PredictorRunInfo& info);
void ParsePredictorRunToml(const std::string& path, VideoPredictorOptions* options, PredictorRunInfo* info);

/// Normalises actions [..., 4] / states [..., 5] with the run's statistics.
torch::Tensor NormalizeActions(const torch::Tensor& a, const dataset::NormStats& s);
torch::Tensor NormalizeStates(const torch::Tensor& x, const dataset::NormStats& s);
torch::Tensor DenormalizeStates(const torch::Tensor& x, const dataset::NormStats& s);

class LearnedPredictor : public Predictor {
 public:
  /// On the CPU the net's convolution weights are made channels-last (in place:
  /// `net` is shared), the layout the planner's convolutions run fastest in.
  LearnedPredictor(VideoPredictor net, PredictorRunInfo info, torch::Device device);
  /// Loads `<dir>/model.pt` and `<dir>/predictor.toml`.
  /// @throws vmpc::Error naming the missing or bad file.
  static std::unique_ptr<LearnedPredictor> Load(const std::string& dir, torch::Device device);
  /// Writes the run folder files atomically.
  static void Save(const std::string& dir, VideoPredictor& net, const PredictorRunInfo& info);

  PredictorOutput Predict(const PredictorInput& input) override;
  std::vector<std::string> camera_names() const override { return info_.camera_names; }
  int image_height() const override { return info_.image_height; }
  int image_width() const override { return info_.image_width; }
  const PredictorRunInfo& info() const { return info_; }
  VideoPredictor& net() { return net_; }

 private:
  VideoPredictor net_;
  PredictorRunInfo info_;
  torch::Device device_;
};

}  // namespace vmpc::predictor
