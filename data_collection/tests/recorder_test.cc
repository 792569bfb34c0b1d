#include "vmpc/data_collection/recorder.h"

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

}  // namespace
}  // namespace vmpc::data_collection
