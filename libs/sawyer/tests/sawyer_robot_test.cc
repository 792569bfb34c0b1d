// The Sawyer backend against fake_sawyer on a real rosmaster: the shared
// robot conformance suite, and every safety stop.
#include "vmpc/sawyer/sawyer_robot.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <functional>
#include <chrono>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <ros/topic.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Float32.h>
#include <std_msgs/Int32.h>

#include "ros_graph.h"
#include "ros_msgs.h"
#include <intera_core_msgs/EndpointState.h>
#include <intera_core_msgs/JointCommand.h>
#include "vmpc/core/error.h"
#include "vmpc/robot/testing/conformance.h"
#include "vmpc/testing/error_of.h"

namespace vmpc::sawyer {
namespace {

using robot::StepStatus;
using robot::testing::RobotConformance;
using robot::testing::RobotFactory;
using testing::RosGraph;

/// Fast moves for the fake; its kinematics put "neutral" at x, y, z, yaw = (0.62, 0, 0.3, 0).
SawyerOptions FakeOptions() {
  SawyerOptions o;
  o.neutral_joints = {0.62, 0.0, 0.3, 0.0, 0, 0, 0};
  o.move_duration = 0.15;
  o.neutral_duration = 0.2;
  o.settle_timeout = 0.5;
  o.startup_timeout = 10;
  return o;
}

std::unique_ptr<robot::Robot> MakeFaked(const SawyerOptions& o = FakeOptions(),
                                        const std::vector<std::string>& fake_params = {}) {
  RosGraph::Get().EnsureFake(fake_params);
  return MakeSawyerRobot(o);
}

INSTANTIATE_TEST_SUITE_P(Sawyer, RobotConformance, ::testing::Values(RobotFactory{"fake_sawyer", [] { return MakeFaked(); }}));

/// Publishes a Bool once a subscriber (the fake, up to 10 s after it started)
/// is connected, and gives it 300 ms to act.
void PublishWhenHeard(ros::Publisher& p, const std::string& topic, bool value) {
  for (int i = 0; i < 1000 && p.getNumSubscribers() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GT(p.getNumSubscribers(), 0u) << topic;
  std_msgs::Bool b;
  b.data = value;
  p.publish(b);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
}

/// Sets one of the fake's fault switches (latched) and waits until it took effect.
void SetFault(const std::string& topic, bool on) {
  static ros::NodeHandle nh;
  static std::map<std::string, ros::Publisher> pubs;
  if (!pubs.count(topic)) pubs[topic] = nh.advertise<std_msgs::Bool>(topic, 1, /*latch=*/true);
  PublishWhenHeard(pubs[topic], topic, on);
}

/// Publishes one message on a topic as another node would (not latched).
void PublishOnce(const std::string& topic, bool value) {
  static ros::NodeHandle nh;
  ros::Publisher p = nh.advertise<std_msgs::Bool>(topic, 1);
  PublishWhenHeard(p, topic, value);
}

/// With `fault` on, a step of +3 cm in x ends with `status` and the arm holds
/// where `start` left it; with it off again the next step moves the 3 cm.
/// Returns the failed step's detail for the caller's checks.
std::string ExpectTheFaultHoldsTheArm(robot::Robot& robot, const robot::Observation& start, const std::string& fault,
                                      StepStatus status) {
  SetFault(fault, true);
  const auto r = robot.Step({0.03, 0, 0, 0});
  EXPECT_EQ(r.status, status) << fault << ": " << r.detail;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto held = robot.Observe();
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(held.state[d], start.state[d], 0.003) << fault << ", axis " << d;
  SetFault(fault, false);
  const auto again = robot.Step({0.03, 0, 0, 0});
  EXPECT_EQ(again.status, StepStatus::kOk) << fault << ": " << again.detail;
  EXPECT_NEAR(again.observation.state[0] - start.state[0], 0.03, 0.006) << fault;
  return r.detail;
}

TEST(SawyerSafety, IkFailureEndsTheStepAndTheArmHolds) {
  auto robot = MakeFaked();
  const auto start = robot->Reset(4);
  const std::string detail = ExpectTheFaultHoldsTheArm(*robot, start, "/fake_sawyer/ik_fail", StepStatus::kIkFailed);
  EXPECT_NE(detail.find("IK failed for ("), std::string::npos) << detail;
  EXPECT_NE(detail.find("result_type -1 (IK_FAILED)"), std::string::npos) << detail;
}

/// The fake's latest joint positions (right_j0..right_j6).
std::vector<double> LatestJoints() {
  static ros::NodeHandle nh;
  const auto m = ros::topic::waitForMessage<sensor_msgs::JointState>("/robot/joint_states", nh, ros::Duration(5));
  return m ? m->position : std::vector<double>{};
}

// IK is biased towards the configured posture: the fake's redundant joints
// take the nullspace goal's values (without the bias they stay at 0).
TEST(SawyerIk, BiasesTowardsThePosture) {
  SawyerOptions o = FakeOptions();
  o.ik_posture = {0.62, 0.0, 0.3, 0.0, 0.1, 0.2, 0.3};
  auto robot = MakeFaked(o);
  robot->Reset(16);
  ASSERT_EQ(robot->Step({0.02, 0, 0, 0}).status, StepStatus::kOk);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto q = LatestJoints();
  ASSERT_EQ(q.size(), 7u);
  for (int j = 4; j < 7; ++j) EXPECT_NEAR(q[j], o.ik_posture[j], 0.01) << "right_j" << j;
}

/// A subscription served on a queue and spinner of its own (nothing else
/// of the test's node is spun); callbacks stop before it goes.
template <class M>
class OwnQueueSubscriber {
 public:
  OwnQueueSubscriber(const std::string& topic, std::function<void(const typename M::ConstPtr&)> on) {
    nh_.setCallbackQueue(&queue_);
    sub_ = nh_.subscribe<M>(topic, 1000, std::move(on));
    spinner_.start();
  }
  ~OwnQueueSubscriber() { spinner_.stop(); }

 private:
  ros::NodeHandle nh_;
  ros::CallbackQueue queue_;
  ros::Subscriber sub_;
  ros::AsyncSpinner spinner_{1, &queue_};
};

/// Records the joint commands the backend streams: before Arm() the latest
/// one (what the arm holds), after it every one.
class CommandRecorder {
 public:
  explicit CommandRecorder(bool armed = false) : armed_(armed) {}
  bool WaitForFirst() {
    for (int i = 0; i < 1000 && received_ == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return received_ > 0;
  }
  void Arm() { armed_ = true; }
  std::vector<std::vector<double>> commands() {
    std::lock_guard<std::mutex> lock(mu_);
    return commands_;
  }
  std::vector<double> held() {
    std::lock_guard<std::mutex> lock(mu_);
    return held_;
  }

 private:
  std::mutex mu_;
  std::vector<std::vector<double>> commands_;
  std::vector<double> held_;
  std::atomic<bool> armed_;
  std::atomic<int> received_{0};
  OwnQueueSubscriber<intera_core_msgs::JointCommand> sub_{  // last: it calls into the members above
      "/robot/limb/right/joint_command", [this](const intera_core_msgs::JointCommandConstPtr& m) {
        std::lock_guard<std::mutex> lock(mu_);
        ++received_;
        if (armed_)
          commands_.push_back(m->position);
        else
          held_ = m->position;
      }};
};

// A move starts from the measured joints: an arm that lags behind its last
// command (here: a slow fake) is not driven on from where it was told to be.
TEST(SawyerMotion, AMoveStartsFromTheMeasuredJoints) {
  SawyerOptions o = FakeOptions();
  o.settle_timeout = 0.05;
  auto robot = MakeFaked(o, {"_joint_speed:=0.01"});
  robot->Reset(19);  // the slow arm does not reach the start pose: it lags
  CommandRecorder recorder;
  ASSERT_TRUE(recorder.WaitForFirst()) << "no joint commands reach the test";
  const auto measured = LatestJoints();
  recorder.Arm();
  robot->Step({0.0, 0.0, 0, 0});
  const auto commands = recorder.commands();
  const auto held = recorder.held();
  RosGraph::Get().EnsureFake();
  ASSERT_EQ(measured.size(), 7u);
  ASSERT_FALSE(commands.empty());
  ASSERT_EQ(held.size(), 7u);
  auto off = [&](const std::vector<double>& c) {
    double d = 0;
    for (int j = 0; j < 3; ++j) d = std::max(d, std::abs(c[j] - measured[j]));
    return d;
  };
  ASSERT_GT(off(held), 0.02) << "the arm did not lag behind its command";
  double nearest = 1e9;
  for (const auto& c : commands) nearest = std::min(nearest, off(c));
  EXPECT_LT(nearest, 0.01) << "no command of the move started at the measured joints";
}

/// Records the endpoint positions the robot reports.
class EndpointRecorder {
 public:
  std::vector<std::array<double, 3>> positions() {
    std::lock_guard<std::mutex> lock(mu_);
    return positions_;
  }

 private:
  std::mutex mu_;
  std::vector<std::array<double, 3>> positions_;
  OwnQueueSubscriber<intera_core_msgs::EndpointState> sub_{  // last: it calls into the members above
      "/robot/limb/right/endpoint_state", [this](const intera_core_msgs::EndpointStateConstPtr& m) {
        std::lock_guard<std::mutex> lock(mu_);
        positions_.push_back({m->pose.position.x, m->pose.position.y, m->pose.position.z});
      }};
};

/// The largest distance of the endpoint from the straight line of a 20 cm
/// move in y from the workspace centre, with sawyer.path_waypoints = n, on
/// the fake whose joints turn about the base.
double LargestDeviationFromTheLine(int n) {
  SawyerOptions o = FakeOptions();
  o.path_waypoints = n;
  o.move_duration = 0.6;
  o.start_spread = 1e-3;  // the start at the workspace centre, x 0.625, y 0
  o.workspace.low[1] = -0.3;
  o.workspace.high[1] = 0.3;
  o.workspace.action_low[1] = -0.25;
  o.workspace.action_high[1] = 0.25;
  auto robot = MakeFaked(o, {"_kinematics:=polar", "_joint_speed:=5"});
  const auto start = robot->Reset(4);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EndpointRecorder recorder;
  const auto r = robot->Step({0, 0.2, 0, 0});
  EXPECT_EQ(r.status, StepStatus::kOk) << r.detail;
  EXPECT_NEAR(r.observation.state[1] - start.state[1], 0.2, 0.01);
  const std::array<double, 3> a = {start.state[0], start.state[1], start.state[2]};
  const std::array<double, 3> d = {0, 0.2, 0};
  double largest = 0;
  const auto positions = recorder.positions();
  EXPECT_GT(positions.size(), 30u);
  for (const auto& p : positions) {
    const double s = std::clamp(((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1] + (p[2] - a[2]) * d[2]) / 0.04, 0.0, 1.0);
    largest = std::max(largest, std::hypot(p[0] - a[0] - s * d[0], p[1] - a[1] - s * d[1], p[2] - a[2] - s * d[2]));
  }
  return largest;
}

// A move follows the straight line between the measured pose and the
// target, the arm turning about its base: joint-space interpolation (the old
// move, path_waypoints = 1) bows ~8 mm off a 20 cm line; through the line's
// IK waypoints the arm stays within 1.5 mm of it.
TEST(SawyerMotion, AMoveFollowsTheStraightLine) {
  const double joint_space = LargestDeviationFromTheLine(1);
  const double line = LargestDeviationFromTheLine(10);
  RosGraph::Get().EnsureFake();
  EXPECT_GT(joint_space, 0.005) << "the joint-space move no longer bows: the test cannot tell the two apart";
  EXPECT_LT(line, 0.0015) << "joint space " << joint_space << " m";
  RecordProperty("deviation_mm", std::to_string(1000 * joint_space) + " joint space, " + std::to_string(1000 * line) + " line");
}

// Intera's named neutral pose (the robot's parameter, as intera_interface's
// move_to_neutral reads it) replaces sawyer.neutral_joints: the reset's move
// to neutral ends there; a pose of the wrong length is a start-up error.
TEST(SawyerMotion, TheNeutralPoseIsTheRobotsNamedOne) {
  MakeFaked();  // the first robot of a process initialises ROS; the fake is up
  const std::string param = "/named_poses/right/poses/neutral";
  std::vector<double> fakes;
  ASSERT_TRUE(ros::param::get(param, fakes)) << "the fake sets " << param;
  const std::vector<double> named = {0.6, 0.05, 0.28, 0.1, 0, 0, 0};
  ros::param::set(param, named);
  CommandRecorder recorder(/*armed=*/true);
  {
    auto robot = MakeSawyerRobot(FakeOptions());
    robot->Reset(3);
  }
  ros::param::set(param, std::vector<double>{0.6, 0.05});
  const std::string e = vmpc::testing::ErrorOf([&] { MakeSawyerRobot(FakeOptions()); });
  ros::param::set(param, fakes);
  EXPECT_EQ(e, "sawyer: /named_poses/right/poses/neutral has 2 joint angles, expected 7 (sawyer.joint_names); fix "
               "the robot's named poses or set sawyer.neutral_parameter = \"\" to use sawyer.neutral_joints");
  double nearest = 1e9;
  for (const auto& c : recorder.commands()) {
    double d = 0;
    for (int j = 0; j < 7 && c.size() == 7; ++j) d = std::max(d, std::abs(c[j] - named[j]));
    nearest = std::min(nearest, d);
  }
  EXPECT_LT(nearest, 1e-6) << "the arm was never commanded to the robot's neutral pose";
}

// An IK failure from the measured joints is retried from the neutral ones.
TEST(SawyerIk, RetriesFromTheNeutralSeed) {
  auto robot = MakeFaked();
  const auto start = robot->Reset(17);
  SetFault("/fake_sawyer/ik_fail_measured_seed", true);
  const auto r = robot->Step({0.02, 0, 0, 0});
  SetFault("/fake_sawyer/ik_fail_measured_seed", false);
  ASSERT_EQ(r.status, StepStatus::kOk) << r.detail;
  EXPECT_NEAR(r.observation.state[0] - start.state[0], 0.02, 0.006);
}

TEST(SawyerSafety, StaleCameraEndsTheStep) {
  auto robot = MakeFaked();
  robot->Reset(5);
  SetFault("/fake_sawyer/freeze_cameras", true);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  const auto r = robot->Step({0.0, 0.02, 0, 0});
  EXPECT_EQ(r.status, StepStatus::kStaleCamera);
  EXPECT_NE(r.detail.find("s old (limit 0.6 s)"), std::string::npos) << r.detail;
  EXPECT_NE(vmpc::testing::ErrorOf([&] { robot->Observe(); }).find("sawyer observe: stale_camera: camera 'front'"),
            std::string::npos);
  SetFault("/fake_sawyer/freeze_cameras", false);
  EXPECT_EQ(robot->Step({0.0, 0.02, 0, 0}).status, StepStatus::kOk);
}

// A camera that re-sends one image with fresh stamps is frozen all the same.
TEST(SawyerSafety, RepeatedFramesEndTheStep) {
  auto robot = MakeFaked();
  robot->Reset(18);
  SetFault("/fake_sawyer/repeat_frames", true);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const auto r = robot->Step({0.0, 0.02, 0, 0});
  SetFault("/fake_sawyer/repeat_frames", false);
  EXPECT_EQ(r.status, StepStatus::kStaleCamera);
  EXPECT_NE(r.detail.find("camera 'front' sent the same image "), std::string::npos) << r.detail;
  EXPECT_NE(r.detail.find(" times in a row (a frozen camera or driver; sawyer.max_frame_repeats = 15)"), std::string::npos)
      << r.detail;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(robot->Step({0.0, 0.02, 0, 0}).status, StepStatus::kOk);
}

TEST(SawyerSafety, DisabledRobotEndsTheStep) {
  auto robot = MakeFaked();
  robot->Reset(6);
  SetFault("/fake_sawyer/disable", true);
  const auto r = robot->Step({0.02, 0, 0, 0});
  EXPECT_EQ(r.status, StepStatus::kDisabled);
  EXPECT_EQ(r.detail, "the robot is disabled (/robot/state: enabled = false); enable it and rerun");
  EXPECT_NE(vmpc::testing::ErrorOf([&] { robot->Reset(6); }).find("sawyer reset: before moving: disabled"),
            std::string::npos);
  SetFault("/fake_sawyer/disable", false);
}

// An operator who disables the arm between episodes is not overruled: the
// next reset reports it instead of enabling the arm again.
TEST(SawyerEnable, AnOperatorsDisableIsNotUndone) {
  auto robot = MakeFaked();
  robot->Reset(13);
  PublishOnce("/robot/set_super_enable", false);
  EXPECT_NE(vmpc::testing::ErrorOf([&] { robot->Reset(13); })
                .find("sawyer reset: before moving: disabled: the robot is disabled (/robot/state: enabled = false)"),
            std::string::npos);
}

// A robot that restarts comes back disabled and stays so: nothing latched
// re-enables it when it reconnects.
TEST(SawyerEnable, ARestartedRobotIsNotReenabled) {
  auto robot = MakeFaked();
  robot->Reset(14);
  RosGraph::Get().KillFake();
  RosGraph::Get().EnsureFake();
  // until the new fake's state reaches the robot (its endpoint may come
  // first, while the robot still holds the old fake's "enabled")
  robot::StepResult r;
  for (int i = 0; i < 40 && (i == 0 || r.status != StepStatus::kDisabled); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    r = robot->Step({0, 0, 0, 0});
  }
  EXPECT_EQ(r.status, StepStatus::kDisabled) << r.detail;
}

// A robot stopped by an e-stop that was released is reset only when the
// config asks for it.
TEST(SawyerEnable, AStoppedRobotIsResetOnlyWhenAsked) {
  RosGraph::Get().EnsureFake();
  StartRos(FakeOptions().node_name);  // the fault switches publish before any robot exists
  SetFault("/fake_sawyer/estop", true);
  SetFault("/fake_sawyer/estop", false);  // released: the robot stays stopped
  {
    auto robot = MakeFaked();
    EXPECT_NE(vmpc::testing::ErrorOf([&] { robot->Reset(15); })
                  .find("enabled = false, stopped: release the e-stop, and reset it or set sawyer.reset_when_stopped = true"),
              std::string::npos);
  }
  SawyerOptions o = FakeOptions();
  o.reset_when_stopped = true;
  auto robot = MakeFaked(o);
  EXPECT_NO_THROW(robot->Reset(15));
}

TEST(SawyerSafety, StopFlagEndsTheStep) {
  std::atomic<bool> stop{false};
  SawyerOptions o = FakeOptions();
  o.stop = &stop;
  auto robot = MakeFaked(o);
  robot->Reset(7);
  stop = true;
  const auto r = robot->Step({0.02, 0, 0, 0});
  EXPECT_EQ(r.status, StepStatus::kStopped);
  EXPECT_EQ(r.detail, "stopped by the operator (Ctrl-C)");
}

// Intera's collision detection ends the step with its own status, and the arm
// holds; once it clears, the next step moves again.
TEST(SawyerSafety, ACollisionEndsTheStepAndTheArmHolds) {
  auto robot = MakeFaked();
  const auto start = robot->Reset(9);
  EXPECT_EQ(ExpectTheFaultHoldsTheArm(*robot, start, "/fake_sawyer/collision", StepStatus::kCollision),
            "the robot detected a collision (/robot/limb/right/collision_detection_state): clear what the arm "
            "ran into and rerun");
}

// IK_IN_COLLISION (a target the arm would reach only through itself or the
// table) is an IK failure named as such; the neutral-seed retry fails too, and
// the arm holds.
TEST(SawyerSafety, IkInCollisionEndsTheStepAndTheArmHolds) {
  auto robot = MakeFaked();
  const auto start = robot->Reset(10);
  const std::string detail =
      ExpectTheFaultHoldsTheArm(*robot, start, "/fake_sawyer/ik_in_collision", StepStatus::kIkFailed);
  EXPECT_NE(detail.find("result_type -2 (IK_IN_COLLISION)"), std::string::npos) << detail;
}

// An endpoint state that Intera marks invalid ends the step: the pose it
// carries is not where the arm is.
TEST(SawyerSafety, AnInvalidEndpointEndsTheStep) {
  auto robot = MakeFaked();
  robot->Reset(11);
  SetFault("/fake_sawyer/invalid_endpoint", true);
  const auto r = robot->Step({0.02, 0, 0, 0});
  EXPECT_EQ(r.status, StepStatus::kDisabled);
  EXPECT_EQ(r.detail, "/robot/limb/right/endpoint_state reports an invalid pose");
  SetFault("/fake_sawyer/invalid_endpoint", false);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(robot->Step({0.02, 0, 0, 0}).status, StepStatus::kOk);
}

/// How often the fake's arm stopped following for lack of commands (-1: no answer).
int CommandTimeouts() {
  static ros::NodeHandle nh;
  const auto m = ros::topic::waitForMessage<std_msgs::Int32>("/fake_sawyer/command_timeouts", nh, ros::Duration(5));
  return m ? m->data : -1;
}

// The arm is commanded faster than Intera's 5 Hz command timeout through every
// wait of a reset and a step (the move, settling, the fingers at 100 mm/s);
// once the backend is gone the commands stop and the fake's arm times out.
TEST(SawyerMotion, CommandsKeepComingThroughEveryWait) {
  SawyerOptions o = FakeOptions();
  o.reflex.enabled = true;
  RosGraph::Get().KillFake();
  {
    auto robot = MakeFaked(o, {"_gripper_max_speed:=100"});
    robot->Reset(12);
    robot::StepResult r;
    for (int i = 0; i < 3 && !r.observation.gripper_closed; ++i) r = robot->Step({0, 0, -0.2, 0});
    ASSERT_EQ(r.status, StepStatus::kOk) << r.detail;
    EXPECT_TRUE(r.observation.gripper_closed);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    EXPECT_EQ(CommandTimeouts(), 0);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(CommandTimeouts(), 1) << "the fake's command timeout did not fire once the commands stopped";
  RosGraph::Get().EnsureFake();
}

// A slow IK service (0.3 s a call, longer than Intera's 0.2 s command
// timeout) holds up neither the command stream nor the step: every step
// still arrives where it was sent.
TEST(SawyerMotion, ASlowIkServiceDoesNotStarveTheArm) {
  RosGraph::Get().KillFake();
  {
    auto robot = MakeFaked(FakeOptions(), {"_ik_latency:=0.3"});
    const auto start = robot->Reset(14);
    robot::StepResult r;
    for (int i = 0; i < 2; ++i) {
      r = robot->Step({0.02, 0, 0, 0});
      ASSERT_EQ(r.status, StepStatus::kOk) << r.detail;
    }
    EXPECT_NEAR(r.observation.state[0] - start.state[0], 0.04, 0.008);
    EXPECT_EQ(CommandTimeouts(), 0);
  }
  RosGraph::Get().EnsureFake();
}

TEST(SawyerSafety, LostConnectionEndsTheStep) {
  auto robot = MakeFaked();
  robot->Reset(8);
  RosGraph::Get().KillFake();
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  const auto r = robot->Step({0.02, 0, 0, 0});
  EXPECT_EQ(r.status, StepStatus::kConnectionLost);
  EXPECT_NE(r.detail.find("no endpoint state on /robot/limb/right/endpoint_state for"), std::string::npos) << r.detail;
}

TEST(SawyerStartup, NamesWhatDidNotAnswer) {
  RosGraph::Get().KillFake();
  SawyerOptions o = FakeOptions();
  o.startup_timeout = 0.5;
  const std::string e = vmpc::testing::ErrorOf([&] { MakeSawyerRobot(o); });
  EXPECT_NE(e.find("sawyer: no endpoint state on /robot/limb/right/endpoint_state after 0.5 s; ROS_MASTER_URI=http://127.0.0.1:"),
            std::string::npos) << e;
}

// A robot of another Intera version is refused at start-up, both versions named.
TEST(SawyerStartup, AnotherInteraVersionIsRefused) {
  RosGraph::Get().EnsureFake({"_software_version:=9.9.0"});
  SawyerOptions o = FakeOptions();
  const std::string e = vmpc::testing::ErrorOf([&] { MakeSawyerRobot(o); });
  RosGraph::Get().EnsureFake();
  EXPECT_NE(e.find(StrCat("sawyer: the robot runs Intera 9.9.0 (/manifest/robot_software/version/HLR_VERSION_STRING) "
                          "but vmpc was built for Intera ", VMPC_INTERA_VERSION, ": rebuild with -DVMPC_INTERA_VERSION=")),
            std::string::npos) << e;
}

TEST(SawyerGripper, TheReflexClosesLowAndReopensHigh) {
  SawyerOptions o = FakeOptions();
  o.reflex.enabled = true;
  auto robot = MakeFaked(o);
  auto obs = robot->Reset(9);
  EXPECT_FALSE(obs.gripper_closed);
  robot::StepResult r;
  for (int i = 0; i < 3; ++i) r = robot->Step({0, 0, -0.2, 0});  // to the bottom of the workspace
  ASSERT_EQ(r.status, StepStatus::kOk) << r.detail;
  EXPECT_NEAR(r.observation.state[2], o.workspace.low[2], 0.006);
  EXPECT_TRUE(r.observation.gripper_closed);
  EXPECT_EQ(r.observation.state[4], 1.0);
  for (int i = 0; i < 2; ++i) r = robot->Step({0, 0, 0.2, 0});  // up, holding nothing: reopen
  EXPECT_FALSE(r.observation.gripper_closed);
}

/// The latest finger width (mm) the fake's legacy driver published, received
/// on a queue of its own (nothing spins the test's global queue).
class WidthProbe {
 public:
  WidthProbe() {
    nh_.setCallbackQueue(&queue_);
    sub_ = nh_.subscribe<wsg_50_common_legacy::Status>(
        "/wsg_50_driver/status", 10, [this](const wsg_50_common_legacy::StatusConstPtr& m) { width_ = m->width; });
    spinner_.start();
  }
  ~WidthProbe() { spinner_.stop(); }
  double width() const { return width_; }

 private:
  ros::NodeHandle nh_;
  ros::CallbackQueue queue_;
  ros::Subscriber sub_;
  ros::AsyncSpinner spinner_{1, &queue_};
  std::atomic<double> width_{-1};
};

// The step that closes the gripper ends with the fingers closed: the next
// move does not start while they are still travelling (the fake's fingers
// take ~0.9 s at 100 mm/s; the step used to return at once).
TEST(SawyerGripper, TheStepWaitsForTheFingers) {
  SawyerOptions o = FakeOptions();
  o.reflex.enabled = true;
  auto robot = MakeFaked(o, {"_gripper_max_speed:=100"});
  WidthProbe probe;
  robot->Reset(11);
  robot::StepResult r;
  for (int i = 0; i < 3 && !r.observation.gripper_closed; ++i) r = robot->Step({0, 0, -0.2, 0});
  ASSERT_EQ(r.status, StepStatus::kOk) << r.detail;
  ASSERT_TRUE(r.observation.gripper_closed);
  const double width = probe.width();
  EXPECT_GE(width, 0) << "no status from the fake's gripper";
  EXPECT_LE(width, o.gripper.closed_width + o.gripper.width_tolerance + 0.5);
  RosGraph::Get().EnsureFake();
}

// The current driver's Status (float64, metres) is read and converted: the
// closing step ends when the fingers are at 6 mm, long before the timeout it
// would wait out if metres were taken for millimetres.
TEST(SawyerGripper, ReadsTheCurrentDriversStatusInMetres) {
  SawyerOptions o = FakeOptions();
  o.reflex.enabled = true;
  o.gripper.driver = "current";
  o.gripper.wait_timeout = 20;
  auto robot = MakeFaked(o, {"_wsg_driver:=current"});
  robot->Reset(12);
  const auto t0 = std::chrono::steady_clock::now();
  robot::StepResult r;
  for (int i = 0; i < 3 && !r.observation.gripper_closed; ++i) r = robot->Step({0, 0, -0.2, 0});
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.status, StepStatus::kOk) << r.detail;
  EXPECT_TRUE(r.observation.gripper_closed);
  EXPECT_LT(secs, 10.0);
  RosGraph::Get().EnsureFake();
}

/// Puts an object of `width_mm` between the fake's fingers (0: none), latched.
void ObjectInGripper(float width_mm) {
  static ros::NodeHandle nh;
  static ros::Publisher p = nh.advertise<std_msgs::Float32>("/fake_sawyer/object_in_gripper", 1, /*latch=*/true);
  for (int i = 0; i < 1000 && p.getNumSubscribers() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GT(p.getNumSubscribers(), 0u) << "/fake_sawyer/object_in_gripper";
  std_msgs::Float32 m;
  m.data = width_mm;
  p.publish(m);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
}

// Closing on a 40 mm object, the fingers stop on it and the driver reports
// the grip force (legacy) or HOLDING (current): the closing step ends on the
// force, not on a width it never reaches nor on the 20 s timeout, the
// observation says grasping, and the reflex keeps the gripper closed on the
// way up (with nothing in hand it reopens: TheReflexClosesLowAndReopensHigh).
TEST(SawyerGripper, AGripOnAnObjectStopsOnItAndHoldsIt) {
  for (const std::string driver : {"legacy", "current"}) {
    SawyerOptions o = FakeOptions();
    o.reflex.enabled = true;
    o.gripper.driver = driver;
    o.gripper.wait_timeout = 20;
    auto robot = MakeFaked(o, {"_wsg_driver:=" + driver});
    ObjectInGripper(40);
    robot->Reset(13);
    const auto t0 = std::chrono::steady_clock::now();
    robot::StepResult r;
    for (int i = 0; i < 3 && !r.observation.gripper_closed; ++i) r = robot->Step({0, 0, -0.2, 0});
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(r.status, StepStatus::kOk) << driver << ": " << r.detail;
    EXPECT_TRUE(r.observation.gripper_closed) << driver;
    EXPECT_TRUE(r.observation.grasping) << driver;
    EXPECT_LT(secs, 10.0) << driver;
    for (int i = 0; i < 2; ++i) r = robot->Step({0, 0, 0.2, 0});
    ASSERT_EQ(r.status, StepStatus::kOk) << driver << ": " << r.detail;
    EXPECT_TRUE(r.observation.gripper_closed) << driver << ": the reflex dropped what it held";
    ObjectInGripper(0);
  }
  RosGraph::Get().EnsureFake();
}

// A client of the other Status version never gets a status (roscpp drops
// the connection on the MD5): start-up says which setting to check.
TEST(SawyerGripper, AnotherDriverVersionIsAClearStartupError) {
  SawyerOptions o = FakeOptions();
  o.gripper.driver = "current";
  o.startup_timeout = 6;  // the rest of the fake (restarted by the tests before) is up by then
  RosGraph::Get().EnsureFake();
  const std::string e = vmpc::testing::ErrorOf([&] { MakeSawyerRobot(o); });
  EXPECT_NE(e.find("no gripper status on /wsg_50_driver/status (is the wsg_50_driver running, and does "
                   "`rosmsg md5 wsg_50_common/Status` on the robot give the MD5 of sawyer.gripper.driver = \"current\"?"),
            std::string::npos) << e;
}

TEST(SawyerCameras, FramesFollowTheArm) {
  auto robot = MakeFaked();
  const auto a = robot->Reset(10);
  const auto r = robot->Step({0, 0.07, 0, 0});
  ASSERT_EQ(r.status, StepStatus::kOk) << r.detail;
  EXPECT_EQ(a.cameras[0].native.width, 160);
  EXPECT_NE(a.cameras[0].image.rgb, r.observation.cameras[0].image.rgb) << "the gripper moved, the image did not";
  EXPECT_GT(r.observation.cameras[0].stamp, a.cameras[0].stamp);
}

// The fake's cameras run on clocks of their own (as two webcams do): an
// observation's frames carry different stamps, each from after the move
// began and within sawyer.max_frame_skew of the other.
TEST(SawyerCameras, EachCameraKeepsItsOwnStamps) {
  const SawyerOptions o = FakeOptions();
  auto robot = MakeFaked(o);
  robot->Reset(14);
  int differ = 0;
  for (int i = 0; i < 4; ++i) {
    const double before = ros::Time::now().toSec();
    const auto r = robot->Step({0, i % 2 ? 0.03 : -0.03, 0, 0});
    ASSERT_EQ(r.status, StepStatus::kOk) << r.detail;
    const auto& c = r.observation.cameras;
    ASSERT_EQ(c.size(), 2u);
    for (const auto& cam : c) EXPECT_GT(cam.stamp, before);
    EXPECT_LE(std::abs(c[0].stamp - c[1].stamp), o.max_frame_skew);
    differ += c[0].stamp != c[1].stamp;
  }
  EXPECT_EQ(differ, 4) << "the two cameras' frames were stamped together";
}

}  // namespace
}  // namespace vmpc::sawyer
