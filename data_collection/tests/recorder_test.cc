#include "vmpc/data_collection/recorder.h"

#include <cmath>

#include <gtest/gtest.h>

#include "fixtures.h"

namespace vmpc::data_collection {
namespace {

TEST(Recorder, EpisodeMatchesTheSchemaAndIsDeterministic) {
  auto robot = sim::MakeSimRobot(testing::TinySim());
  const auto e = testing::ShortExploration();
  const RecordedEpisode a = RecordEpisode(*robot, e, 7, 3, false, "h");
  ASSERT_EQ(a.stats.status, robot::StepStatus::kOk);
  const dataset::Trajectory& t = a.trajectory;
  EXPECT_NO_THROW(dataset::ValidateTrajectory(t, "episode"));
  EXPECT_EQ(t.num_frames, 13);
  EXPECT_EQ(t.num_objects, 2);
  EXPECT_EQ(t.meta.camera_names, (std::vector<std::string>{"front", "side"}));
  EXPECT_EQ(t.meta.config_hash, "h");
  // another robot, another order of episodes: the same trajectory 3
  auto other = sim::MakeSimRobot(testing::TinySim());
  RecordEpisode(*other, e, 7, 4, false, "h");
  const RecordedEpisode b = RecordEpisode(*other, e, 7, 3, false, "h");
  EXPECT_EQ(a.trajectory.images, b.trajectory.images);
  EXPECT_EQ(a.trajectory.obj_poses, b.trajectory.obj_poses);
  // actions are the exploration's, repeated
  EXPECT_EQ(t.actions[0], t.actions[4]);
}

TEST(Recorder, StoresTheExecutedActionsAndRedrawsByAttempt) {
  auto robot = sim::MakeSimRobot(testing::TinySim());
  robot::ExplorationOptions e = testing::ShortExploration();
  e.sigma_z = 0.5;  // most draws beyond the robot's dz bounds of ±0.2
  const RecordedEpisode a = RecordEpisode(*robot, e, 7, 3, false, "h");
  const auto& ws = robot->workspace();
  int at_bound = 0;
  for (size_t i = 0; i < a.trajectory.actions.size(); ++i) {
    const int k = static_cast<int>(i % 4);
    EXPECT_GE(a.trajectory.actions[i], static_cast<float>(ws.action_low[k])) << "action value " << i;
    EXPECT_LE(a.trajectory.actions[i], static_cast<float>(ws.action_high[k])) << "action value " << i;
    at_bound += k == 2 && std::abs(std::abs(a.trajectory.actions[i]) - 0.2f) < 1e-6f;
  }
  EXPECT_GT(at_bound, 0) << "the test's draws should reach the dz bound";
  // attempt 0 is the trajectory of (seed, index); a re-drawn attempt is another scene, itself deterministic
  const RecordedEpisode b = RecordEpisode(*robot, e, 7, 3, false, "h", 0);
  const RecordedEpisode c = RecordEpisode(*robot, e, 7, 3, false, "h", 1);
  const RecordedEpisode d = RecordEpisode(*robot, e, 7, 3, false, "h", 1);
  EXPECT_EQ(a.trajectory.images, b.trajectory.images);
  EXPECT_NE(a.trajectory.images, c.trajectory.images);
  EXPECT_EQ(c.trajectory.images, d.trajectory.images);
}

// explore.aim_at_object: macro-actions aimed through an object move the objects more than the walk alone
// (the same scenes: attempt 0 of each index), and the aimed trajectory is itself deterministic.
TEST(Recorder, AimedExplorationPushesMoreThanTheWalk) {
  auto robot = sim::MakeSimRobot(testing::TinySim());
  robot::ExplorationOptions walk = testing::ShortExploration(), aimed = walk;
  aimed.aim_at_object = 1.0;
  double moved_walk = 0, moved_aimed = 0;
  for (int i = 0; i < 6; ++i) {
    moved_walk += RecordEpisode(*robot, walk, 11, i, false, "h").stats.max_object_displacement;
    moved_aimed += RecordEpisode(*robot, aimed, 11, i, false, "h").stats.max_object_displacement;
  }
  EXPECT_GT(moved_aimed, 2 * moved_walk) << "aimed " << moved_aimed << " m, walk " << moved_walk << " m";
  const RecordedEpisode a = RecordEpisode(*robot, aimed, 11, 2, false, "h");
  const RecordedEpisode b = RecordEpisode(*robot, aimed, 11, 2, false, "h");
  EXPECT_EQ(a.trajectory.actions, b.trajectory.actions);
  EXPECT_EQ(a.trajectory.images, b.trajectory.images);
  EXPECT_EQ(a.trajectory.num_frames, 13);
}

}  // namespace
}  // namespace vmpc::data_collection
