#include "vmpc/training/tracking_metrics.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/flow/warp.h"

namespace vmpc::training {
namespace {

// one sequence, two objects, two steps on an 8×10 image: object 0 moves
// 3 px right per step, object 1 stays at rest
struct Scene {
  torch::Tensor start = torch::tensor({{{2.0f, 4.0f}, {7.0f, 1.0f}}});                         // [1, 2, 2]
  torch::Tensor truth = torch::tensor({{{{5.0f, 4.0f}, {7.0f, 1.0f}}, {{8.0f, 4.0f}, {7.0f, 1.0f}}}});  // [1, 2, 2, 2]
  torch::Tensor Moved(const torch::Tensor& positions) const {                                  // [1, T, K, 2] -> maps
    return torch::stack({flow::SplatPoints(positions.select(1, 0), 8, 10), flow::SplatPoints(positions.select(1, 1), 8, 10)},
                        1);
  }
};

TEST(PixelTracking, ADistributionThatFollowsTheObjectCostsNothingAndStandingStillCostsItsMotion) {
  Scene s;
  PixelTrackingSums sums;
  AddPixelTracking(s.Moved(s.truth), s.start, s.truth, sums);
  ASSERT_EQ(sums.model.size(), 2u);
  // only object 0 moved: counted once per step
  EXPECT_EQ(sums.count[0], 1);
  EXPECT_EQ(sums.count[1], 1);
  EXPECT_NEAR(sums.model[0], 0, 1e-5);
  EXPECT_NEAR(sums.model[1], 0, 1e-5);
  EXPECT_NEAR(sums.stay_put[0], 3, 1e-5);
  EXPECT_NEAR(sums.stay_put[1], 6, 1e-5);
  EXPECT_NEAR(sums.mean[1], 0, 1e-5);
  // a model that leaves the distributions where they are scores as standing still
  PixelTrackingSums still;
  AddPixelTracking(s.Moved(s.start.unsqueeze(1).expand({1, 2, 2, 2})), s.start, s.truth, still);
  EXPECT_NEAR(still.model[1], still.stay_put[1], 1e-5);
  // sums accumulate over calls
  AddPixelTracking(s.Moved(s.truth), s.start, s.truth, sums);
  EXPECT_EQ(sums.count[1], 2);
  EXPECT_NEAR(sums.stay_put[1], 12, 1e-5);
}

TEST(PixelTracking, AnObjectAtRestThatTheModelDragsAlongIsCountedApart) {
  Scene s;
  // object 1 stays at (7, 1); the model drags it 2 px down at step 1, 4 px at step 2
  auto dragged = s.truth.clone();
  dragged[0][0][1][1] = 3.0f;
  dragged[0][1][1][1] = 5.0f;
  PixelTrackingSums sums;
  AddPixelTracking(s.Moved(dragged), s.start, s.truth, sums);
  ASSERT_EQ(sums.still.size(), 2u);
  EXPECT_EQ(sums.still_count[0], 1);
  EXPECT_EQ(sums.still_count[1], 1);
  EXPECT_NEAR(sums.still[0], 2, 1e-5);
  EXPECT_NEAR(sums.still[1], 4, 1e-5);
  EXPECT_NEAR(sums.still_stay_put[1], 0, 1e-5);  // a delta on a pixel centre: no spread
  // dragged more than 2 px beyond standing still: step 2 only
  EXPECT_EQ(sums.dragged[0], 0);
  EXPECT_EQ(sums.dragged[1], 1);
  // the moved object, followed exactly, costs nothing: the drag is not in `model`
  EXPECT_NEAR(sums.model[1], 0, 1e-5);
  // following every object: nothing dragged
  PixelTrackingSums exact;
  AddPixelTracking(s.Moved(s.truth), s.start, s.truth, exact);
  EXPECT_NEAR(exact.still[0], 0, 1e-5);
  EXPECT_NEAR(exact.still[1], 0, 1e-5);
  EXPECT_EQ(exact.dragged[1], 0);
}

TEST(PixelTracking, TheMeanAloneIgnoresHowFarTheDistributionHasSpread) {
  Scene s;
  // object 0's mass split between 1 px left and 1 px right of its true centre
  // (x = 8) at step 2: the mean is on it, the expected distance is 1 px
  auto left = s.truth.clone(), right = s.truth.clone();
  left[0][1][0][0] = 7.0f;
  right[0][1][0][0] = 9.0f;
  auto moved = 0.5 * s.Moved(left) + 0.5 * s.Moved(right);
  PixelTrackingSums sums;
  AddPixelTracking(moved, s.start, s.truth, sums);
  EXPECT_NEAR(sums.model[1], 1, 1e-4);
  EXPECT_NEAR(sums.mean[1], 0, 1e-4);
  EXPECT_LE(sums.mean[0], sums.model[0] + 1e-6);
}

TEST(PixelTracking, AHedgingModelMakesPartOfTheMotionAndAnImpreciseOneMovesAcrossIt) {
  Scene s;
  // object 0 moves 3 px right at step 1. Hedging: a third of its mass moves
  // with it, the rest stays: the mean makes 1 px of the 3 along, none across.
  auto off_truth = s.truth.clone();
  PixelTrackingSums hedged;
  AddPixelTracking((s.Moved(s.truth) + 2 * s.Moved(s.start.unsqueeze(1).expand({1, 2, 2, 2}))) / 3, s.start, s.truth,
                   hedged);
  EXPECT_NEAR(hedged.motion[0], 3, 1e-5);
  EXPECT_NEAR(hedged.along[0] / hedged.motion[0], 1.0 / 3, 1e-4);
  EXPECT_NEAR(hedged.across[0], 0, 1e-4);
  // imprecise: all of it moves 3 px right and 2 px down
  off_truth[0][0][0][1] = 6.0f;
  PixelTrackingSums off;
  AddPixelTracking(s.Moved(off_truth), s.start, s.truth, off);
  EXPECT_NEAR(off.along[0] / off.motion[0], 1, 1e-4);
  EXPECT_NEAR(off.across[0], 2, 1e-4);
  // only the counted objects: object 1 did not move
  EXPECT_EQ(off.count[0], 1);
}

TEST(PixelTracking, AnObjectAtRestOverTheContextIsCountedAsAnOnset) {
  Scene s;
  // object 0 came 3 px from the left into the last context frame (in motion),
  // a second scene's object 0 stood still there: only that one is an onset
  const auto moving_before = s.start - torch::tensor({{{3.0f, 0.0f}, {0.0f, 0.0f}}});
  PixelTrackingSums sums;
  const auto stay = s.Moved(s.start.unsqueeze(1).expand({1, 2, 2, 2}));
  AddPixelTracking(stay, s.start, s.truth, sums, 1.0, 2.0, moving_before);
  EXPECT_EQ(sums.count[0], 1);
  EXPECT_EQ(sums.onset_count[0], 0);
  AddPixelTracking(stay, s.start, s.truth, sums, 1.0, 2.0, s.start);
  EXPECT_EQ(sums.count[0], 2);
  EXPECT_EQ(sums.onset_count[0], 1);
  EXPECT_NEAR(sums.onset[0], 3, 1e-5);
  EXPECT_NEAR(sums.onset_stay_put[0], 3, 1e-5);
  // without `before` no onsets are counted
  PixelTrackingSums none;
  AddPixelTracking(stay, s.start, s.truth, none);
  EXPECT_EQ(none.onset_count[0], 0);
  EXPECT_THROW(AddPixelTracking(stay, s.start, s.truth, none, 1.0, 2.0, s.truth), Error);
}

TEST(PixelTracking, TheLossIsTheMeanExpectedDistanceOfEveryObjectInsideAndHasGradients) {
  Scene s;
  // standing still: object 0 is 3 and 6 px off, object 1 (at rest) 0 px
  auto moved = s.Moved(s.start.unsqueeze(1).expand({1, 2, 2, 2}).contiguous()).requires_grad_(true);
  auto loss = ObjectTrackingLoss(moved, s.start, s.truth);
  EXPECT_NEAR(loss.item<double>(), (3 + 6 + 0 + 0) / 4.0, 1e-5);
  loss.backward();
  ASSERT_TRUE(moved.grad().defined());
  EXPECT_GT(moved.grad().abs().sum().item<double>(), 0);
  // following the objects costs nothing; an object outside the image is left out
  EXPECT_NEAR(ObjectTrackingLoss(s.Moved(s.truth), s.start, s.truth).item<double>(), 0, 1e-5);
  auto outside = s.truth.clone();
  outside[0][1][0][0] = 12.0f;
  EXPECT_NEAR(ObjectTrackingLoss(s.Moved(s.start.unsqueeze(1).expand({1, 2, 2, 2}).contiguous()), s.start, outside)
                  .item<double>(),
              3.0 / 3.0, 1e-5);
}

// balanced: the moved pairs' mean and the resting pairs' mean, weighted
// equally; with one group empty, the other alone.
TEST(PixelTracking, TheBalancedLossWeighsTheMovedPairsAsMuchAsThoseAtRest) {
  Scene s;
  // object 0 moves 0.5 px (at rest: under 1 px) by step 1, 6 px by step 2; object 1 stays
  auto truth = s.truth.clone();
  truth[0][0][0][0] = 2.5f;
  // the model leaves object 0 where it was and drags object 1 2 px down, then 4 px
  auto made = s.start.unsqueeze(1).expand({1, 2, 2, 2}).contiguous();
  made[0][0][1][1] = 3.0f;
  made[0][1][1][1] = 5.0f;
  auto moved = s.Moved(made).requires_grad_(true);
  EXPECT_NEAR(ObjectTrackingLoss(moved, s.start, truth).item<double>(), (0.5 + 6 + 2 + 4) / 4.0, 1e-5);
  auto balanced = ObjectTrackingLoss(moved, s.start, truth, ObjectPairs::kBalanced);
  EXPECT_NEAR(balanced.item<double>(), 0.5 * 6 + 0.5 * (0.5 + 2 + 4) / 3.0, 1e-5);
  balanced.backward();
  EXPECT_GT(moved.grad().abs().sum().item<double>(), 0);
  // the moving threshold is the caller's: at 0.25 px both of object 0's pairs moved
  EXPECT_NEAR(ObjectTrackingLoss(moved, s.start, truth, ObjectPairs::kBalanced, 0.25).item<double>(),
              0.5 * (0.5 + 6) / 2.0 + 0.5 * (2 + 4) / 2.0, 1e-5);
  // nothing moved: the resting pairs' mean alone, as kAll
  auto rest = s.start.unsqueeze(1).expand({1, 2, 2, 2}).contiguous();
  EXPECT_NEAR(ObjectTrackingLoss(moved, s.start, rest, ObjectPairs::kBalanced).item<double>(),
              ObjectTrackingLoss(moved, s.start, rest).item<double>(), 1e-6);
}

TEST(PixelTracking, ObjectsOutsideTheImageAreNotCounted) {
  Scene s;
  auto truth = s.truth.clone();
  truth[0][1][0][0] = 10.5f;  // object 0 leaves the 10 px wide image at step 2
  PixelTrackingSums sums;
  AddPixelTracking(s.Moved(truth), s.start, truth, sums);
  EXPECT_EQ(sums.count[0], 1);
  EXPECT_EQ(sums.count[1], 0);
  EXPECT_EQ(sums.stay_put[1], 0);
}

TEST(PixelTracking, MismatchedShapesAreRefused) {
  Scene s;
  PixelTrackingSums sums;
  try {
    AddPixelTracking(s.Moved(s.truth), s.start.narrow(1, 0, 1), s.truth, sums);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("AddPixelTracking: expected moved [N, T, K, H, W], start [N, K, 2]"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace vmpc::training
