#include "vmpc/data_collection/collector.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "fixtures.h"
#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/dataset/index.h"
#include "vmpc/dataset/io.h"
#include "vmpc/testing/error_of.h"
#include "vmpc/testing/field_list.h"
#include "vmpc/testing/file_size_limit.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc::data_collection {
namespace {
namespace fs = std::filesystem;

CollectOptions Options(const std::string& dir, int n) {
  CollectOptions o;
  o.out_dir = dir;
  o.num_trajectories = n;
  o.seed = 11;
  o.explore = testing::ShortExploration();
  o.config_hash = "cfg1";
  o.make_robot = [] { return sim::MakeSimRobot(testing::TinySim()); };
  o.show_progress = false;
  return o;
}

TEST(Collector, TheCollectKeysReadAndWriteThroughTheirOneFieldList) {
  CollectOptions o;
  o.seed = 5;
  o.min_object_displacement = 0.04;
  o.max_attempts = 3;
  o.num_trajectories = 20;
  o.workers = 2;
  vmpc::testing::ExpectFieldListRoundTrip(o, "collect.max_attempts", "collect.max_attempt");
  // the count and the workers stay out of the data's config hash
  auto cfg = ConfigReader::FromString(FieldsToml(o), "collect.toml");
  CollectOptions back;
  ReadFields(cfg, back, FieldUse::kConfig, FieldPart::kWithoutRunOnly);
  EXPECT_EQ(back.seed, 5u);
  EXPECT_EQ(back.num_trajectories, 100);
  EXPECT_EQ(back.workers, 1);
}

TEST(Collector, WritesAValidDatasetAndSameBytesWithTwoWorkers) {
  vmpc::testing::TempDir one, two;
  const CollectSummary s = Collect(Options(one.path(), 3));
  EXPECT_EQ(s.written, 3);
  EXPECT_EQ(s.failed, 0);
  const auto index = dataset::IndexDataset(one.path());
  EXPECT_EQ(index.trajectories.size(), 3u);
  EXPECT_TRUE(index.invalid.empty());
  auto o = Options(two.path(), 3);
  o.workers = 2;
  Collect(o);
  for (int i = 0; i < 3; ++i) {
    const std::string name = dataset::TrajectoryFileName(i);
    EXPECT_EQ(ReadTextFile(one.path() + "/" + name), ReadTextFile(two.path() + "/" + name)) << name;
  }
}

TEST(Collector, RedrawsTrajectoriesWhoseObjectsDidNotMove) {
  vmpc::testing::TempDir plain, dense;
  auto o = Options(plain.path(), 4);
  o.make_robot = [] {
    auto s = testing::TinySim();
    s.start_near_object = 0;  // random starts: objects are rarely touched
    return sim::MakeSimRobot(s);
  };
  Collect(o);
  o.out_dir = dense.path();
  o.min_object_displacement = 0.02;
  o.max_attempts = 30;
  const CollectSummary s = Collect(o);
  EXPECT_EQ(s.written, 4);
  EXPECT_GT(s.redrawn, 0);
  EXPECT_EQ(s.below_threshold, 0);
  EXPECT_NE(s.Report().find("re-drawn (no object moved far enough): "), std::string::npos) << s.Report();
  int moved_plain = 0;
  for (int i = 0; i < 4; ++i) {
    const std::string name = dataset::TrajectoryFileName(i);
    for (const std::string& dir : {plain.path(), dense.path()}) {
      const dataset::Trajectory t = dataset::ReadTrajectory(dir + "/" + name);
      double moved = 0;  // the largest displacement of an object from its first pose
      for (int f = 1; f < t.num_frames; ++f)
        for (int n = 0; n < t.num_objects; ++n) {
          const float* a = &t.obj_poses[static_cast<size_t>(n) * 7];
          const float* b = &t.obj_poses[(static_cast<size_t>(f) * t.num_objects + n) * 7];
          moved = std::max(moved, static_cast<double>(std::hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2])));
        }
      if (dir == dense.path()) EXPECT_GE(moved, 0.02) << name;
      else moved_plain += moved >= 0.02;
    }
  }
  EXPECT_LT(moved_plain, 4) << "the test needs a trajectory that the re-draw replaces";
  o.min_object_displacement = -1;
  try {
    Collect(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "collect.min_object_displacement must be >= 0 m (0 = keep every trajectory), got -1");
  }
}

TEST(Collector, ResumesAfterAnInterruptedRun) {
  vmpc::testing::TempDir dir;
  // an interrupted run: the stop flag is raised before the second trajectory
  std::atomic<bool> stop{false};
  auto o = Options(dir.path(), 3);
  o.stop = &stop;
  o.make_robot = [&] {
    struct Stopper : robot::Robot {
      std::unique_ptr<robot::Robot> inner;
      std::atomic<bool>* stop;
      int resets = 0;
      robot::Observation Reset(std::uint64_t s) override {
        if (++resets == 1) stop->store(true);
        return inner->Reset(s);
      }
      robot::Observation Observe() override { return inner->Observe(); }
      robot::StepResult Step(const robot::Action& a) override { return inner->Step(a); }
      const robot::Workspace& workspace() const override { return inner->workspace(); }
      std::vector<std::string> camera_names() const override { return inner->camera_names(); }
      int image_height() const override { return inner->image_height(); }
      int image_width() const override { return inner->image_width(); }
      std::string name() const override { return inner->name(); }
      robot::SimPrivileged* privileged() override { return inner->privileged(); }
    };
    auto r = std::make_unique<Stopper>();
    r->inner = sim::MakeSimRobot(testing::TinySim());
    r->stop = &stop;
    return r;
  };
  const CollectSummary first = Collect(o);
  EXPECT_TRUE(first.interrupted);
  EXPECT_EQ(first.written, 1);
  // a crash mid-write left a temporary of a dead process behind
  { std::ofstream(dir.path() + "/.traj_000002.h5.partial-999999") << "half"; }
  const CollectSummary second = Collect(Options(dir.path(), 3));
  EXPECT_EQ(second.kept, 1);
  EXPECT_EQ(second.written, 2);
  EXPECT_FALSE(fs::exists(dir.path() + "/.traj_000002.h5.partial-999999"));
  // the resumed files equal a run that was never interrupted
  vmpc::testing::TempDir clean;
  Collect(Options(clean.path(), 3));
  for (int i = 0; i < 3; ++i) {
    const std::string name = dataset::TrajectoryFileName(i);
    EXPECT_EQ(ReadTextFile(dir.path() + "/" + name), ReadTextFile(clean.path() + "/" + name)) << name;
  }
}

// A full disk (a file-size limit here) stops the run with what is safe:
// the file that failed, how many are complete, and that a rerun resumes.
TEST(Collector, FullDiskSaysWhatIsComplete) {
  vmpc::testing::TempDir dir;
  const std::string want = "writing " + dir.path() + "/traj_000000.h5 failed: File too large; 0 of 2 trajectories "
                           "are complete in " + dir.path() + ": free space (or fix the directory) and rerun the "
                           "same command to collect the rest";
  EXPECT_EQ(vmpc::testing::WithFileSizeLimit(8192, [&] {
              try {
                Collect(Options(dir.path(), 2));
              } catch (const Error& e) {
                return e.what() == want ? 0 : 4;
              }
              return 5;
            }),
            0);
  EXPECT_FALSE(fs::exists(dir.path() + "/traj_000000.h5"));
}

TEST(Collector, RefusesADirectoryOfAnotherConfig) {
  vmpc::testing::TempDir dir;
  Collect(Options(dir.path(), 1));
  auto o = Options(dir.path(), 2);
  o.config_hash = "cfg2";
  try {
    Collect(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), dir.path() + "/traj_000000.h5 was collected with another config (config_hash cfg1, "
                                                  "this run cfg2); collect into a new --out directory, or rerun with "
                                                  "the config saved in " + dir.path() + "/config.toml");
  }
}

TEST(Collector, ShardsOfAnotherConfigAreRefused) {
  // shard 1 of another config owns none of shard 0's files, yet may not mix
  // its trajectories into the directory
  vmpc::testing::TempDir dir;
  auto o = Options(dir.path(), 4);
  o.explore.macro_actions = 1;
  o.shard_count = 2;
  EXPECT_EQ(Collect(o).written, 2);
  o.shard_index = 1;
  o.config_hash = "cfg2";
  EXPECT_EQ(vmpc::testing::ErrorOf([&] { Collect(o); }),
            dir.path() + " is being collected with another config (config_hash cfg1 in " + dir.path() +
                "/.vmpc.config_hash, this run cfg2); collect into a new --out directory, or rerun with the config "
                "saved in " + dir.path() + "/config.toml");
  EXPECT_FALSE(fs::exists(dir.path() + "/traj_000001.h5"));
  o.config_hash = "cfg1";
  EXPECT_EQ(Collect(o).written, 2);
}

TEST(Collector, ShardsPartitionTheIndices) {
  vmpc::testing::TempDir dir;
  auto o = Options(dir.path(), 5);
  o.explore.macro_actions = 1;
  o.shard_index = 1;
  o.shard_count = 2;
  EXPECT_EQ(Collect(o).written, 2);  // 1 and 3
  EXPECT_TRUE(fs::exists(dir.path() + "/traj_000001.h5"));
  EXPECT_FALSE(fs::exists(dir.path() + "/traj_000000.h5"));
  o.shard_index = 0;
  EXPECT_EQ(Collect(o).written, 3);  // 0, 2 and 4
  EXPECT_EQ(dataset::IndexDataset(dir.path()).trajectories.size(), 5u);
  int i = 0, n = 0;
  ParseShard("2/4", i, n);
  EXPECT_EQ(i, 2);
  EXPECT_EQ(n, 4);
  EXPECT_THROW(ParseShard("4/4", i, n), Error);
  EXPECT_THROW(ParseShard("1", i, n), Error);
}

}  // namespace
}  // namespace vmpc::data_collection
