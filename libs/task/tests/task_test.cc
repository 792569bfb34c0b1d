#include "vmpc/task/task.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "vmpc/core/fs.h"
#include "vmpc/sim/sim_robot.h"
#include "vmpc/testing/error_of.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc::task {
namespace {

using vmpc::testing::ErrorOf;
using vmpc::testing::TempDir;

std::unique_ptr<robot::Robot> Robot() {
  sim::SimRobotOptions o;
  o.start_near_object = 0;
  return sim::MakeSimRobot(o);
}

Task Handmade() {
  Task t;
  for (const char* name : {"front", "side"}) {
    CameraTask c;
    c.name = name;
    c.goal_image = viz::Image(48, 64, {10, 20, 30});
    c.goal_points = {{10.5, 20}};
    c.start_image = viz::Image(48, 64, {1, 2, 3});
    c.start_points = {{40, 7.25}};
    t.cameras.push_back(c);
  }
  return t;
}

TEST(Task, GenerationIsDeterministicAndRespectsTheSetsDistances) {
  auto robot = Robot();
  for (const char* name : {"long", "short"}) {
    const TaskSetOptions set = TaskSetByName(name, 6);
    EXPECT_EQ(set.min_start_px, 12);
    for (std::uint64_t seed : {1, 2, 3}) {
      const Task a = GenerateSimTask(*robot, seed, set);
      const Task b = GenerateSimTask(*robot, seed, set);
      EXPECT_EQ(a.sim.seed, b.sim.seed);
      EXPECT_EQ(a.sim.object, b.sim.object);
      EXPECT_EQ(a.cameras[0].goal_image.rgb, b.cameras[0].goal_image.rgb);
      EXPECT_EQ(a.cameras[1].start_points, b.cameras[1].start_points);
      EXPECT_GE(a.sim.distance(), set.distance_min - 1e-9) << name << " seed " << seed;
      EXPECT_LE(a.sim.distance(), set.distance_max + 1e-9) << name << " seed " << seed;
      EXPECT_NE(a.cameras[0].goal_image.rgb, a.cameras[0].start_image.rgb);
      // the goal point is where the object was placed: far from the start point in the image
      const auto& c = a.cameras[0];
      // ... at least twice the success threshold in the first camera: doing nothing fails
      EXPECT_GE(std::hypot(c.goal_points[0][0] - c.start_points[0][0], c.goal_points[0][1] - c.start_points[0][1]), 12)
          << name << " seed " << seed;
    }
  }
  EXPECT_NE(GenerateSimTask(*robot, 1, TaskSetByName("long", 6)).cameras[0].goal_points,
            GenerateSimTask(*robot, 2, TaskSetByName("long", 6)).cameras[0].goal_points);
}

TEST(Task, ResetToTaskRebuildsTheStartScene) {
  auto robot = Robot();
  const Task t = GenerateSimTask(*robot, 4, TaskSetByName("short", 6));
  robot->Reset(99);
  const auto obs = ResetToTask(*robot, t);
  EXPECT_EQ(obs.cameras[0].image.rgb, t.cameras[0].start_image.rgb);
  sim::SimRobotOptions other;
  other.scene.workspace.low[0] = -0.25;  // objects are placed elsewhere
  auto robot3 = sim::MakeSimRobot(other);
  const std::string e = ErrorOf([&] { ResetToTask(*robot3, t); });
  EXPECT_NE(e.find("the task was made with other sim settings"), std::string::npos) << e;
}

TEST(Task, WriteReadRoundTrip) {
  TempDir dir;
  auto robot = Robot();
  const Task t = GenerateSimTask(*robot, 7, TaskSetByName("long", 6));
  const std::string path = dir.path() + "/tasks/t7.toml";
  WriteTask(path, t);
  EXPECT_TRUE(std::filesystem::exists(dir.path() + "/tasks/t7_goal_front.png"));
  const Task r = ReadTask(path);
  ASSERT_EQ(r.cameras.size(), 2u);
  EXPECT_EQ(r.cameras[1].name, "side");
  EXPECT_EQ(r.cameras[1].goal_image.rgb, t.cameras[1].goal_image.rgb);
  EXPECT_NEAR(r.cameras[0].goal_points[0][0], t.cameras[0].goal_points[0][0], 1e-8);
  EXPECT_NEAR(r.cameras[0].start_points[0][1], t.cameras[0].start_points[0][1], 1e-8);
  EXPECT_EQ(r.sim.seed, t.sim.seed);
  EXPECT_EQ(r.sim.object, t.sim.object);
  EXPECT_NEAR(r.sim.distance(), t.sim.distance(), 1e-9);
  EXPECT_TRUE(r.has_start());
  EXPECT_NO_THROW(CheckTaskMatchesRobot(r, robot->camera_names(), 48, 64, path));
}

// --out names a file: nothing is written for an empty path or a directory.
TEST(Task, OutMustNameAFile) {
  TempDir dir;
  EXPECT_EQ(ErrorOf([&] { WriteTask("", Handmade()); }),
            "--out '': name the task file to write (e.g. tasks/t1.toml; its images go beside it), not an empty path");
  EXPECT_EQ(ErrorOf([&] { WriteTask(dir.path(), Handmade()); }),
            "--out '" + dir.path() +
                "': name the task file to write (e.g. tasks/t1.toml; its images go beside it), not a directory");
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

// A simulated task's poses are finite (a NaN goal was once accepted).
TEST(Task, NonFiniteSimPoseIsRefused) {
  TempDir dir;
  auto robot = Robot();
  const std::string path = dir.path() + "/t.toml";
  WriteTask(path, GenerateSimTask(*robot, 3, TaskSetByName("short", 6)));
  std::string text = ReadTextFile(path);
  const auto at = text.find("goal_position = [");
  text.replace(at, text.find('\n', at) - at, "goal_position = [0.1, nan, 0.02]");
  WriteTextFile(path, text);
  // refused where the file is read (no number key takes nan), naming the file and the key
  EXPECT_EQ(ErrorOf([&] { ReadTask(path); }), path + ": key 'sim.goal_position' must be an array of numbers, got an "
                                                     "array [ 0.10000000000000001, nan, 0.02] (numbers must be finite)");
}

TEST(Task, BadFilesGiveClearErrors) {
  TempDir dir;
  const std::string path = dir.path() + "/t.toml";
  WriteTask(path, Handmade());
  // a point outside the image
  std::string text = ReadTextFile(path);
  std::string bad = text;
  bad.replace(bad.find("goal_points = [[10.5, 20]]"), 26, "goal_points = [[70, 20]]");
  WriteTextFile(path, bad);
  EXPECT_EQ(ErrorOf([&] { ReadTask(path); }),
            path + ": camera 'front' goal_points [70, 20] is outside the 64x48 image (x in [0, 63], y in [0, 47])");
  // a missing goal image
  WriteTextFile(path, text);
  std::filesystem::remove(dir.path() + "/t_goal_side.png");
  EXPECT_EQ(ErrorOf([&] { ReadTask(path); }), path + ": camera.side.goal_image = \"t_goal_side.png\": no such image (" +
                                                  dir.path() + "/t_goal_side.png); paths are relative to the task file");
  // a point that is not [x, y]
  WriteTask(path, Handmade());
  bad = text;
  bad.replace(bad.find("start_points = [[40, 7.25]]"), 27, "start_points = [[40]]");
  WriteTextFile(path, bad);
  EXPECT_EQ(ErrorOf([&] { ReadTask(path); }),
            path + ": camera.front.start_points: each point must be [x, y] (pixels at the stored size), got 1 numbers");
  // a camera-count mismatch with the robot
  Task one = Handmade();
  one.cameras.pop_back();
  EXPECT_EQ(ErrorOf([&] { CheckTaskMatchesRobot(one, {"front", "side"}, 48, 64, "t.toml"); }),
            "t.toml: the task's cameras [front] are not the robot's [front, side] (1 vs 2); make the task with this "
            "robot");
  EXPECT_EQ(ErrorOf([] { ReadTask("/nonexistent/t.toml"); }),
            "task file /nonexistent/t.toml does not exist; write one with `vmpc make-task`");
  EXPECT_EQ(ErrorOf([] { TaskSetByName("medium", 6); }), "task set 'medium' does not exist; valid task sets are: long, short");
  EXPECT_EQ(ErrorOf([] { TaskSetByName("long", 0); }), "the success threshold must be > 0 px, got 0");
  auto robot = Robot();
  TaskSetOptions far = TaskSetByName("short", 6);
  far.min_start_px = 200;  // farther than the image is wide
  EXPECT_EQ(ErrorOf([&] { GenerateSimTask(*robot, 1, far); }),
            "task set 'short': no goal 12-18 cm from an object fits inside the workspace, in sight and at least 200 px "
            "from the start in the first camera, in 100 scenes (seed 1); use a larger workspace, other distances or a "
            "smaller success threshold");
}

}  // namespace
}  // namespace vmpc::task
