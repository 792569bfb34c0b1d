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
