#include "vmpc/dataset/index.h"

#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "fixtures.h"
#include "vmpc/core/error.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc::dataset {
namespace {
namespace fs = std::filesystem;

void WriteSynth(const std::string& dir, int n, int cameras = 2) {
  for (int i = 0; i < n; ++i) WriteTrajectory(dir + "/" + TrajectoryFileName(i), SynthTrajectory(testing::TinySynth(cameras), i));
}

TEST(Index, ListsValidReportsInvalidIgnoresPartial) {
  vmpc::testing::TempDir dir;
  WriteSynth(dir.path(), 3);
  { std::ofstream(dir.path() + "/traj_000003.h5") << "garbage"; }
  { std::ofstream(dir.path() + "/.traj_000004.h5.partial-99") << "half"; }
  { std::ofstream(dir.path() + "/notes.txt") << "ignored"; }
  // a file with other cameras does not mix in
  WriteTrajectory(dir.path() + "/traj_000005.h5", SynthTrajectory(testing::TinySynth(1), 5));

  const DatasetIndex index = IndexDataset(dir.path());
  ASSERT_EQ(index.trajectories.size(), 3u);
  EXPECT_EQ(fs::path(index.trajectories[2].path).filename(), "traj_000002.h5");
  ASSERT_EQ(index.invalid.size(), 2u);
  EXPECT_EQ(fs::path(index.invalid[0].first).filename(), "traj_000003.h5");
  EXPECT_NE(index.invalid[1].second.find("cameras differ"), std::string::npos) << index.invalid[1].second;
  EXPECT_EQ(index.partial.size(), 1u);
}

// What is not a trajectory file is skipped and named, never a hang or an
// abort of the whole index: a FIFO, a symlink loop; a name with more digits
// than an index is not a trajectory name.
TEST(Index, OddEntriesAreSkipped) {
  vmpc::testing::TempDir dir;
  WriteSynth(dir.path(), 2);
  ASSERT_EQ(mkfifo((dir.path() + "/traj_000002.h5").c_str(), 0600), 0);
  fs::create_symlink(dir.path() + "/traj_000003.h5", dir.path() + "/traj_000003.h5");
  { std::ofstream(dir.path() + "/traj_99999999999999999999.h5") << "x"; }
  const DatasetIndex index = IndexDataset(dir.path());
  EXPECT_EQ(index.trajectories.size(), 2u);
  ASSERT_EQ(index.invalid.size(), 2u);
  EXPECT_NE(index.invalid[0].second.find("not a regular file"), std::string::npos) << index.invalid[0].second;
  EXPECT_NE(index.invalid[1].second.find("Too many levels of symbolic links"), std::string::npos);
}

TEST(Index, MissingDirectory) {
  try {
    IndexDataset("/nonexistent/data");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "dataset directory /nonexistent/data does not exist or is not a directory");
  }
}

DatasetIndex FakeIndex(int n) {
  DatasetIndex index;
  for (int i = 0; i < n; ++i) {
    TrajectoryInfo info;
    info.path = "/d/" + TrajectoryFileName(i);
    index.trajectories.push_back(info);
  }
  return index;
}

TEST(Index, SplitIsDeterministicByNameAndStableAsDataGrows) {
  const Split a = SplitByName(FakeIndex(200), 0.1);
  const Split b = SplitByName(FakeIndex(200), 0.1);
  EXPECT_EQ(a.validation, b.validation);
  EXPECT_EQ(a.train.size() + a.validation.size(), 200u);
  EXPECT_GT(a.validation.size(), 8u);
  EXPECT_LT(a.validation.size(), 35u);
  // the first 200 files stay on their side when 200 more arrive
  const Split grown = SplitByName(FakeIndex(400), 0.1);
  for (auto v : a.validation) EXPECT_NE(std::find(grown.validation.begin(), grown.validation.end(), v), grown.validation.end());
}

TEST(Index, TinySplitHasBothSides) {
  const Split s = SplitByName(FakeIndex(2), 0.1);
  EXPECT_EQ(s.train.size(), 1u);
  EXPECT_EQ(s.validation.size(), 1u);
  EXPECT_EQ(SplitByName(FakeIndex(3), 0.0).validation.size(), 0u);
}

TEST(Index, NormStatsMatchHandComputation) {
  vmpc::testing::TempDir dir;
  WriteSynth(dir.path(), 2);
  const DatasetIndex index = IndexDataset(dir.path());
  const NormStats s = ComputeNormStats(index, {0, 1});
  double sum = 0, sq = 0, n = 0;
  for (int i = 0; i < 2; ++i) {
    const Trajectory t = ReadTrajectory(index.trajectories[i].path);
    for (int r = 0; r < 30; ++r) {
      const double v = t.actions[r * 4 + 0];
      sum += v;
      sq += v * v;
      ++n;
    }
  }
  EXPECT_NEAR(s.action_mean[0], sum / n, 1e-9);
  EXPECT_NEAR(s.action_std[0], std::sqrt(sq / n - (sum / n) * (sum / n)), 1e-9);
  // pooling parts is the same as one index over the same trajectories
  const NormStats pooled = ComputeNormStats(std::vector<StatsPart>{{&index, {0}}, {&index, {1}}});
  EXPECT_NEAR(pooled.action_std[0], s.action_std[0], 1e-12);
  EXPECT_NEAR(pooled.state_mean[1], s.state_mean[1], 1e-12);
  EXPECT_EQ(s.state_std[4], 1.0);  // the gripper never closes in synthetic data: constant -> std 1
  EXPECT_EQ(s.state_mean[4], 0.0);
}

}  // namespace
}  // namespace vmpc::dataset
