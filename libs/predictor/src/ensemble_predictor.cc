#include "vmpc/predictor/ensemble_predictor.h"

#include <torch/torch.h>

#include "vmpc/core/error.h"
#include "vmpc/core/text.h"

namespace vmpc::predictor {
namespace {

// The members' mean of one output field; undefined where the first member left it undefined.
at::Tensor MembersMean(const std::vector<PredictorOutput>& outs, at::Tensor PredictorOutput::*field) {
  if (!(outs.front().*field).defined()) return {};
  at::Tensor sum = (outs.front().*field).to(torch::kFloat32).clone();
  for (size_t i = 1; i < outs.size(); ++i) sum.add_((outs[i].*field).to(sum.device(), torch::kFloat32));
  return sum.div_(static_cast<double>(outs.size()));
}

}  // namespace

EnsemblePredictor::EnsemblePredictor(std::vector<std::shared_ptr<Predictor>> members, std::vector<std::string> names)
    : members_(std::move(members)) {
  VMPC_CHECK(!members_.empty(), "an ensemble of predictors needs at least one member");
  VMPC_CHECK(names.size() == members_.size(), "an ensemble of ", members_.size(),
             " predictors needs as many names, got ", names.size());
  for (size_t i = 0; i < members_.size(); ++i) {
    VMPC_CHECK(members_[i] != nullptr, "ensemble member ", names[i], " is null");
    const Predictor& a = *members_.front();
    const Predictor& b = *members_[i];
    VMPC_CHECK(b.camera_names() == a.camera_names(), "ensemble member ", names[i], " predicts cameras ",
               ListString(b.camera_names()), " but ", names[0], " predicts ", ListString(a.camera_names()),
               "; an ensemble's members must share their cameras");
    VMPC_CHECK(b.image_height() == a.image_height() && b.image_width() == a.image_width(), "ensemble member ",
               names[i], " predicts ", b.image_height(), "x", b.image_width(), " images but ", names[0], " predicts ",
               a.image_height(), "x", a.image_width());
  }
}

PredictorOutput EnsemblePredictor::Predict(const PredictorInput& input) {
  std::vector<PredictorOutput> outs;
  outs.reserve(members_.size());
  for (auto& m : members_) outs.push_back(m->Predict(input));
  if (outs.size() == 1) return outs.front();
  PredictorOutput mean;
  mean.frames = MembersMean(outs, &PredictorOutput::frames);
  mean.distributions = MembersMean(outs, &PredictorOutput::distributions);
  mean.states = MembersMean(outs, &PredictorOutput::states);
  return mean;
}

}  // namespace vmpc::predictor
