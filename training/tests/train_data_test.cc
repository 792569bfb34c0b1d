#include "vmpc/training/train_data.h"

#include <torch/torch.h>

#include <gtest/gtest.h>

#include "vmpc/dataset/io.h"
#include "vmpc/dataset/synth.h"
#include "vmpc/testing/error_of.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc::training {
namespace {

TEST(TrainData, SplitsEveryDirectoryAndKeepsWeights) {
  vmpc::testing::TempDir a, b;
  dataset::SynthOptions s;
  s.image_height = 8;
  s.image_width = 8;
  for (int i = 0; i < 4; ++i) {
    dataset::WriteTrajectory(a.path() + "/" + dataset::TrajectoryFileName(i), dataset::SynthTrajectory(s, i));
    dataset::WriteTrajectory(b.path() + "/" + dataset::TrajectoryFileName(i), dataset::SynthTrajectory(s, 10 + i));
  }
  const TrainData d = LoadTrainData({{a.path(), 1.0}, {b.path(), 3.0}}, 0.25);
  ASSERT_EQ(d.train.size(), 2u);
  EXPECT_EQ(d.train[1].weight, 3.0);
  EXPECT_EQ(d.train[0].trajectories.size() + d.validation[0].trajectories.size(), 4u);
  EXPECT_EQ(d.shortest_trajectory, 31);
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { LoadTrainData({}, 0.1); }), "--data: name at least one dataset directory");
  // validation is on held-out trajectories or not at all: 0 once validated on the training set
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { LoadTrainData({{a.path(), 1.0}}, 0.0); }),
            "train.validation_fraction must be in (0, 1), got 0: validation needs trajectories that training never sees");
}

// Data parallel: rank r of W trains batch s·W + r at step s, also when the
// loader is made at a later step (a resume).
TEST(TrainData, ShardLoadersArePositionedAtTheirStep) {
  vmpc::testing::TempDir a;
  dataset::SynthOptions s;
  for (int i = 0; i < 6; ++i)
    dataset::WriteTrajectory(a.path() + "/" + dataset::TrajectoryFileName(i), dataset::SynthTrajectory(s, i));
  const TrainData d = LoadTrainData({{a.path(), 1.0}}, 0.2);
  EXPECT_EQ(MakeTrainLoader(d, 3, 2, 0, 0, 0, 1, 5)->Next().index, 5);
  EXPECT_EQ(MakeTrainLoader(d, 3, 2, 0, 0, 0, 2, 3)->Next().index, 6);
  auto rank1 = MakeTrainLoader(d, 3, 2, 0, 0, 1, 2, 3);
  EXPECT_EQ(rank1->Next().index, 7);
  EXPECT_EQ(rank1->Next().index, 9);
}

TEST(TrainData, TensorToImage) {
  auto t = torch::zeros({3, 2, 2});
  t[0][1][0] = 1.0;
  const viz::Image img = TensorToImage(t);
  EXPECT_EQ(img.at(1, 0)[0], 255);
  EXPECT_EQ(img.at(0, 0)[0], 0);
}

}  // namespace
}  // namespace vmpc::training
