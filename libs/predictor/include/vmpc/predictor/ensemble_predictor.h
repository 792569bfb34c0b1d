#pragma once
/// Several trained predictors as one: the mixture that picks each member with
/// equal probability (docs/design.md section 8, "Ensembles").  Its frames,
/// pixel distributions and states are the members' means; the planning cost is
/// linear in the distributions, so a plan's cost under the mixture is the mean
/// of its costs under the members, and a push only one member believes in is
/// promised at half its value.
///
///   EnsemblePredictor both({LearnedPredictor::Load("models/a", cpu), LearnedPredictor::Load("models/b", cpu)});
///   auto out = both.Predict(input);  // the members' mean
#include <memory>
#include <string>
#include <vector>

#include "vmpc/predictor/predictor.h"

namespace vmpc::predictor {

class EnsemblePredictor : public Predictor {
 public:
  /// @throws vmpc::Error when `members` is empty, holds a null, or its members
  /// differ in cameras or image size (named by `names`, one per member).
  EnsemblePredictor(std::vector<std::shared_ptr<Predictor>> members, std::vector<std::string> names);

  /// Every member on the same input (the same latent seed), then their mean.
  PredictorOutput Predict(const PredictorInput& input) override;
  std::vector<std::string> camera_names() const override { return members_.front()->camera_names(); }
  int image_height() const override { return members_.front()->image_height(); }
  int image_width() const override { return members_.front()->image_width(); }
  int size() const { return static_cast<int>(members_.size()); }

 private:
  std::vector<std::shared_ptr<Predictor>> members_;
};

}  // namespace vmpc::predictor
