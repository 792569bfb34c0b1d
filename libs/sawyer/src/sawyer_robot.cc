// The Sawyer over ROS 1: the arm (Intera's IK service, JointCommand
// streaming, endpoint / joint / robot state, enabling); the gripper and the
// cameras are parts of their own (sawyer_gripper.h, sawyer_cameras.h).
#include "vmpc/sawyer/sawyer_robot.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <thread>

#include <intera_core_msgs/CollisionDetectionState.h>
#include <intera_core_msgs/EndpointState.h>
#include <intera_core_msgs/JointCommand.h>
#include <intera_core_msgs/SolvePositionIK.h>

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Empty.h>

#include "vmpc/core/error.h"
#include "vmpc/core/log.h"
#include "vmpc/core/random.h"
#include "ros_common.h"
#include "ros_msgs.h"
#include "sawyer_cameras.h"
#include "sawyer_gripper.h"

namespace vmpc::sawyer {
namespace {

using robot::Observation;
using robot::StepResult;
using robot::StepStatus;
using robot::Target;

constexpr const char* kVersionParameter = "/manifest/robot_software/version/HLR_VERSION_STRING";

class SawyerRobot : public robot::Robot {
 public:
  explicit SawyerRobot(const SawyerOptions& options) : o_(options), reflex_(options.reflex) {
    ValidateSawyerOptions(o_);
    StartRos(o_.node_name);
    nh_ = std::make_unique<ros::NodeHandle>();
    nh_->setCallbackQueue(&queue_);
    endpoint_sub_ = nh_->subscribe(o_.endpoint_topic, 1, &SawyerRobot::OnEndpoint, this, ros::TransportHints().tcpNoDelay());
    joints_sub_ = nh_->subscribe(o_.joint_states_topic, 1, &SawyerRobot::OnJoints, this, ros::TransportHints().tcpNoDelay());
    state_sub_ = nh_->subscribe(o_.robot_state_topic, 1, &SawyerRobot::OnState, this);
    if (!o_.collision_topic.empty())
      collision_sub_ = nh_->subscribe(o_.collision_topic, 1, &SawyerRobot::OnCollision, this, ros::TransportHints().tcpNoDelay());
    command_pub_ = nh_->advertise<intera_core_msgs::JointCommand>(o_.joint_command_topic, 1);
    // not latched: a latched "enable" would re-enable a restarted or
    // operator-disabled arm whenever it (re)connects
    enable_pub_ = nh_->advertise<std_msgs::Bool>(o_.enable_topic, 1);
    reset_pub_ = nh_->advertise<std_msgs::Empty>(o_.reset_topic, 1);
    gripper_ = std::make_unique<SawyerGripper>(*nh_, o_.gripper);
    cameras_ = std::make_unique<SawyerCameras>(*nh_, o_);
    ik_ = nh_->serviceClient<intera_core_msgs::SolvePositionIK>(o_.ik_service);
    spinner_ = std::make_unique<ros::AsyncSpinner>(2, &queue_);
    spinner_->start();
    try {
      WaitForStartup();
    } catch (...) {  // no destructor runs: stop the callbacks before the members go
      Shutdown();
      throw;
    }
    if (o_.auto_enable) Enable();
    {
      std::lock_guard<std::mutex> lock(mu_);
      path_ = {CurrentJointsLocked()};  // hold where the arm is
      segment_start_ = WallNow();
      segment_duration_ = 1e-3;
    }
    streamer_ = std::thread([this] { Stream(); });
    commanded_ = MeasuredTarget();
    log_->info("connected to the Sawyer at {}: {} cameras, gripper {}, workspace x [{}, {}] y [{}, {}] z [{}, {}]",
               MasterUri(), o_.cameras.size(), o_.gripper.type, o_.workspace.low[0], o_.workspace.high[0],
               o_.workspace.low[1], o_.workspace.high[1], o_.workspace.low[2], o_.workspace.high[2]);
  }

  ~SawyerRobot() override { Shutdown(); }

  /// Stops the threads and callbacks that use the members (idempotent).
  void Shutdown() {
    quit_ = true;
    if (streamer_.joinable()) streamer_.join();
    if (spinner_) spinner_->stop();
    if (cameras_) cameras_->Shutdown();
    endpoint_sub_.shutdown();
    joints_sub_.shutdown();
    state_sub_.shutdown();
    collision_sub_.shutdown();
    if (gripper_) gripper_->Shutdown();
  }

  Observation Reset(std::uint64_t seed) override {
    auto fail = [&](const std::string& what, const Problem& p) {
      Hold();
      Fail("sawyer reset: ", what, ": ", robot::StatusName(p.status), ": ", p.detail);
    };
    if (Problem p = Health()) fail("before moving", p);
    // drop what is held, move to neutral, then to a random start pose
    reflex_.Reset();
    gripper_->Set(false);
    if (Problem p = gripper_->Wait()) fail("opening the gripper", p);
    if (Problem p = MoveJoints(o_.neutral_joints, o_.neutral_duration)) fail("moving to neutral", p);
    Rng rng(seed);
    const robot::Workspace& ws = o_.workspace;
    Target start{};
    for (int d = 0; d < 2; ++d) {
      const double c = 0.5 * (ws.low[d] + ws.high[d]), half = 0.5 * (ws.high[d] - ws.low[d]) * o_.start_spread;
      start[d] = rng.Uniform(c - half, c + half);
    }
    start[2] = ws.high[2] - 0.1 * (ws.high[2] - ws.low[2]);
    start[3] = rng.Uniform(-o_.start_yaw, o_.start_yaw);
    start = ws.Clip(start);
    std::vector<double> joints;
    if (Problem p = SolveIk(start, joints)) fail("start pose", p);
    if (Problem p = MoveJoints(joints, 2 * o_.move_duration)) fail("moving to the start pose", p);
    commanded_ = start;
    if (Problem p = Settle(start)) fail("settling at the start pose", p);
    Observation obs;
    if (Problem p = FreshObservation(ros::Time::now().toSec(), obs)) fail("cameras", p);
    return obs;
  }

  Observation Observe() override {
    Observation obs;
    if (Problem p = FreshObservation(ros::Time::now().toSec() - o_.max_frame_age, obs))
      Fail("sawyer observe: ", robot::StatusName(p.status), ": ", p.detail);
    return obs;
  }

  StepResult Step(const robot::Action& action) override {
    StepResult r;
    auto fail = [&](const Problem& p) {
      Hold();
      r.status = p.status;
      r.detail = p.detail;
      r.observation = LatestObservation();
      log_->warn("step stopped: {}: {}; the arm holds its position", robot::StatusName(p.status), p.detail);
      return r;
    };
    if (Problem p = Health()) return fail(p);
    const Target target = o_.workspace.Apply(commanded_, action);
    std::vector<std::vector<double>> path;
    if (Problem p = SolveLine(target, path)) return fail(p);
    if (Problem p = MovePath(std::move(path), o_.move_duration)) return fail(p);
    commanded_ = target;
    if (Problem p = Settle(target)) return fail(p);
    if (o_.gripper.type != "none") {
      const bool close = reflex_.Update(o_.workspace.NormalizedHeight(MeasuredTarget()[2]), gripper_->Grasping());
      if (close != gripper_->closed()) {
        gripper_->Set(close);
        if (Problem p = gripper_->Wait()) return fail(p);
      }
    }
    if (Problem p = FreshObservation(ros::Time::now().toSec(), r.observation)) return fail(p);
    return r;
  }

  const robot::Workspace& workspace() const override { return o_.workspace; }
  std::vector<std::string> camera_names() const override {
    std::vector<std::string> n;
    for (const auto& c : o_.cameras) n.push_back(c.name);
    return n;
  }
  int image_height() const override { return o_.image_height; }
  int image_width() const override { return o_.image_width; }
  std::string name() const override { return "sawyer"; }

 private:
  // --- callbacks (spinner threads) ---
  void OnEndpoint(const intera_core_msgs::EndpointState& m) {
    std::lock_guard<std::mutex> lock(mu_);
    position_ = {m.pose.position.x, m.pose.position.y, m.pose.position.z};
    orientation_ = {m.pose.orientation.w, m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z};
    endpoint_valid_ = m.valid;
    endpoint_received_ = WallNow();
  }
  void OnJoints(const sensor_msgs::JointState& m) {
    std::lock_guard<std::mutex> lock(mu_);
    for (size_t i = 0; i < m.name.size() && i < m.position.size(); ++i) joints_[m.name[i]] = m.position[i];
    joints_received_ = WallNow();
  }
  void OnCollision(const intera_core_msgs::CollisionDetectionState& m) {
    std::lock_guard<std::mutex> lock(mu_);
    collision_ = m.collision_state;
    collision_received_ = WallNow();
  }
  void OnState(const RobotStateMsg& m) {
    std::lock_guard<std::mutex> lock(mu_);
    have_state_ = true;
    enabled_ = m.enabled;
    estop_ = m.stopped;
  }

  // --- arm ---
  std::vector<double> CurrentJointsLocked() const {
    std::vector<double> q;
    for (const auto& n : o_.joint_names) {
      auto it = joints_.find(n);
      q.push_back(it == joints_.end() ? 0.0 : it->second);
    }
    return q;
  }

  /// The joint target streamed now: along path_ on a minimum-jerk profile
  /// over segment_duration_.
  std::vector<double> StreamedLocked() const {
    return InterpolatePath(path_, MinimumJerk((WallNow() - segment_start_) / segment_duration_));
  }

  /// Streams the interpolated joint target at command_rate_hz, also while
  /// holding (Intera drops out of position mode when commands stop).
  void Stream() {
    const auto period = std::chrono::duration<double>(1.0 / o_.command_rate_hz);
    auto next = std::chrono::steady_clock::now();
    intera_core_msgs::JointCommand cmd;
    cmd.mode = intera_core_msgs::JointCommand::POSITION_MODE;
    cmd.names = o_.joint_names;
    while (!quit_) {
      {
        std::lock_guard<std::mutex> lock(mu_);
        cmd.position = StreamedLocked();
      }
      cmd.header.stamp = ros::Time::now();
      command_pub_.publish(cmd);
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      std::this_thread::sleep_until(next);
    }
  }

  /// Keeps the arm where the streamed target is now.
  void Hold() {
    std::lock_guard<std::mutex> lock(mu_);
    path_ = {StreamedLocked()};
  }

  /// A joint-space move to `target` (the resets' moves).
  Problem MoveJoints(const std::vector<double>& target, double duration) { return MovePath({target}, duration); }

  /// Streams the joints from the measured ones through `path` (the
  /// waypoints after the start) over `duration`, and waits for it.
  Problem MovePath(std::vector<std::vector<double>> path, double duration) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      // from where the arm is, not from where it was told to be: an arm that
      // lags (blocked, slow) is not sent a jump back to the old path
      path.insert(path.begin(), CurrentJointsLocked());
      path_ = std::move(path);
      segment_start_ = WallNow();
      segment_duration_ = duration;
    }
    const double end = WallNow() + duration;
    while (WallNow() < end) {
      if (Problem p = Health()) return p;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return {};
  }

  /// Waits (up to settle_timeout) for the endpoint to reach the target; a
  /// pose that is not reached (e.g. blocked by an object) is logged, not an error.
  Problem Settle(const Target& target) {
    const double end = WallNow() + o_.settle_timeout;
    double err = 0;
    while (true) {
      if (Problem p = Health()) return p;
      const Target at = MeasuredTarget();
      err = std::sqrt(std::pow(at[0] - target[0], 2) + std::pow(at[1] - target[1], 2) + std::pow(at[2] - target[2], 2));
      if (err <= o_.position_tolerance || WallNow() >= end) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (err > o_.position_tolerance) log_->debug("target not reached within {} s: {:.4f} m off", o_.settle_timeout, err);
    return {};
  }

  /// IK for a target, seeded with the measured joints and biased towards
  /// sawyer.ik_posture; a failure is retried once from the neutral joints (as
  /// the authors' code does) before it ends the step.
  Problem SolveIk(const Target& target, std::vector<double>& joints) {
    std::vector<double> measured;
    {
      std::lock_guard<std::mutex> lock(mu_);
      measured = CurrentJointsLocked();
    }
    Problem p = SolveIkFrom(target, measured, joints);
    if (p.status != StepStatus::kIkFailed) return p;
    log_->debug("IK from the measured joints failed ({}); retrying from the neutral joints", p.detail);
    if (!SolveIkFrom(target, o_.neutral_joints, joints)) return {};
    return p;
  }

  Problem SolveIkFrom(const Target& target, const std::vector<double>& seed_joints, std::vector<double>& joints) {
    std::vector<std::vector<double>> solutions;
    Problem p = SolveIkBatch({target}, seed_joints, solutions);
    if (!p) joints = solutions[0];
    return p;
  }

  /// The joint path of a move along the straight line from the measured pose
  /// to `target`: its path_waypoints poses in one IK request seeded with the
  /// measured joints.  The target's own solution is SolveIk's (with its retry);
  /// a line whose intermediate poses have no solution becomes a joint-space move.
  Problem SolveLine(const Target& target, std::vector<std::vector<double>>& path) {
    path.clear();
    if (o_.path_waypoints > 1) {
      std::vector<double> measured;
      {
        std::lock_guard<std::mutex> lock(mu_);
        measured = CurrentJointsLocked();
      }
      const std::vector<Target> line = StraightLine(MeasuredTarget(), target, o_.path_waypoints);
      Problem p = SolveIkBatch(line, measured, path);
      if (!p) return {};
      if (p.status != StepStatus::kIkFailed) return p;
      log_->debug("IK along the straight line failed ({}); moving in joint space", p.detail);
      path.clear();
    }
    std::vector<double> joints;
    if (Problem p = SolveIk(target, joints)) return p;
    path.push_back(std::move(joints));
    return {};
  }

  /// One IK request for several poses, each seeded with `seed_joints` and
  /// biased towards the posture; any pose without a solution fails it.
  Problem SolveIkBatch(const std::vector<Target>& targets, const std::vector<double>& seed_joints,
                       std::vector<std::vector<double>>& solutions) {
    intera_core_msgs::SolvePositionIK srv;
    srv.request.seed_mode = intera_core_msgs::SolvePositionIKRequest::SEED_USER;
    const bool bias = o_.ik_nullspace_gain > 0;
    sensor_msgs::JointState seed, posture;
    seed.name = o_.joint_names;
    seed.position = seed_joints;
    if (bias) {
      posture.name = o_.joint_names;
      posture.position = o_.ik_posture.empty() ? o_.neutral_joints : o_.ik_posture;
    }
    for (const Target& target : targets) {
      geometry_msgs::PoseStamped pose;
      pose.header.stamp = ros::Time::now();
      pose.header.frame_id = o_.base_frame;
      pose.pose.position.x = target[0];
      pose.pose.position.y = target[1];
      pose.pose.position.z = target[2];
      const auto q = YawToQuaternion(target[3], o_.down_quaternion);
      pose.pose.orientation.w = q[0];
      pose.pose.orientation.x = q[1];
      pose.pose.orientation.y = q[2];
      pose.pose.orientation.z = q[3];
      srv.request.pose_stamp.push_back(pose);
      srv.request.seed_angles.push_back(seed);
      srv.request.use_nullspace_goal.push_back(bias);
      srv.request.nullspace_goal.push_back(posture);
      srv.request.nullspace_gain.push_back(o_.ik_nullspace_gain);
      srv.request.tip_names.push_back(o_.tip_name);
    }
    if (!ik_.call(srv))
      return {StepStatus::kConnectionLost,
              StrCat("IK service ", o_.ik_service, " did not answer (a service of another Intera version than ",
                     VMPC_INTERA_VERSION, " refuses every call: its checksum differs)")};
    solutions.clear();
    for (size_t k = 0; k < targets.size(); ++k) {
      const Target& target = targets[k];
      const std::string where = StrCat("(", target[0], ", ", target[1], ", ", target[2], ", yaw ", target[3], ")",
                                       targets.size() > 1 ? StrCat(", pose ", k + 1, " of ", targets.size(), " on the line") : "");
      if (srv.response.result_type.size() <= k || srv.response.joints.size() <= k)
        return {StepStatus::kIkFailed, StrCat("IK returned no solution for ", where)};
      const int code = srv.response.result_type[k];
      if (code <= 0)
        return {StepStatus::kIkFailed,
                StrCat("IK failed for ", where, ": result_type ", code,
                       code == -1 ? " (IK_FAILED)" : code == -2 ? " (IK_IN_COLLISION)" : code == -3 ? " (IK_ENDPOINT_DOES_NOT_EXIST)" : "")};
      const sensor_msgs::JointState& sol = srv.response.joints[k];
      std::vector<double> joints;
      for (const auto& n : o_.joint_names) {
        auto it = std::find(sol.name.begin(), sol.name.end(), n);
        if (it == sol.name.end() || static_cast<size_t>(it - sol.name.begin()) >= sol.position.size())
          return {StepStatus::kIkFailed, StrCat("IK solution for ", where, " lacks joint '", n, "'")};
        joints.push_back(sol.position[it - sol.name.begin()]);
      }
      solutions.push_back(std::move(joints));
    }
    return {};
  }

  Target MeasuredTarget() const {
    std::lock_guard<std::mutex> lock(mu_);
    return {position_[0], position_[1], position_[2], QuaternionToYaw(orientation_, o_.down_quaternion)};
  }

  /// Asks Intera to enable the arm (at start-up only), as intera_sdk's
  /// robot_enable.py does: a stopped robot is reset first when
  /// sawyer.reset_when_stopped says so, then set_super_enable is published at
  /// 10 Hz until /robot/state says enabled (up to 2 s each).  If it does not,
  /// the next health check reports kDisabled.
  void Enable() {
    auto wait_for = [&](auto done, auto publish) {
      const double end = WallNow() + 2.0;
      for (double next = 0; WallNow() < end;) {
        {
          std::lock_guard<std::mutex> lock(mu_);
          if (have_state_ && done()) return true;
        }
        if (WallNow() >= next) publish(), next = WallNow() + 0.1;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      return false;
    };
    bool stopped = false;
    wait_for([&] { return true; }, [] {});  // the first /robot/state
    {
      std::lock_guard<std::mutex> lock(mu_);
      stopped = estop_;
    }
    if (stopped && !o_.reset_when_stopped) {
      log_->warn("the robot is stopped (e-stop); not resetting it (sawyer.reset_when_stopped = false)");
      return;
    }
    if (stopped) {
      log_->info("the robot is stopped: resetting it ({})", o_.reset_topic);
      wait_for([&] { return !estop_; }, [&] { reset_pub_.publish(std_msgs::Empty()); });
    }
    std_msgs::Bool b;
    b.data = true;
    wait_for([&] { return enabled_; }, [&] { enable_pub_.publish(b); });
  }

  /// Expected outcomes that end an episode, in the order they are checked.
  Problem Health() const {
    if (o_.stop != nullptr && o_.stop->load()) return {StepStatus::kStopped, "stopped by the operator (Ctrl-C)"};
    if (!ros::ok()) return {StepStatus::kConnectionLost, "ROS has shut down"};
    std::lock_guard<std::mutex> lock(mu_);
    const double now = WallNow();
    if (now - endpoint_received_ > o_.connection_timeout)
      return {StepStatus::kConnectionLost, StrCat("no endpoint state on ", o_.endpoint_topic, " for ",
                                                  std::round((now - endpoint_received_) * 100) / 100, " s (master ",
                                                  MasterUri(), ")")};
    if (have_state_ && !enabled_)
      return {StepStatus::kDisabled,
              StrCat("the robot is disabled (", o_.robot_state_topic, ": enabled = false",
                     estop_ ? ", stopped: release the e-stop, and reset it or set sawyer.reset_when_stopped = true"
                            : "",
                     "); enable it and rerun")};
    if (!endpoint_valid_) return {StepStatus::kDisabled, StrCat(o_.endpoint_topic, " reports an invalid pose")};
    // Intera publishes the state at 100 Hz; a report older than the
    // connection timeout is not a collision now
    if (collision_ && now - collision_received_ <= o_.connection_timeout)
      return {StepStatus::kCollision, StrCat("the robot detected a collision (", o_.collision_topic,
                                             "): clear what the arm ran into and rerun")};
    return {};
  }

  /// The cameras' frames with the arm's and the gripper's state.
  Observation Build(std::vector<robot::CameraFrame> frames) const {
    Observation obs;
    obs.cameras = std::move(frames);
    const Target at = MeasuredTarget();
    obs.gripper_closed = gripper_->closed();
    obs.state = {at[0], at[1], at[2], at[3], obs.gripper_closed ? 1.0 : 0.0};
    obs.grasping = gripper_->Grasping();
    return obs;
  }

  Observation LatestObservation() const { return Build(cameras_->Latest()); }

  /// Frames stamped at or after `since` from every camera, checked
  /// (SawyerCameras::Fresh), with the arm's state.
  Problem FreshObservation(double since, Observation& obs) {
    std::vector<robot::CameraFrame> frames;
    Problem p = cameras_->Fresh(since, frames);
    if (!frames.empty()) obs = Build(std::move(frames));
    return p;
  }

  /// Everything the robot needs has answered once, or a clear error.
  void WaitForStartup() {
    const double end = WallNow() + o_.startup_timeout;
    auto missing = [&]() -> std::string {
      std::lock_guard<std::mutex> lock(mu_);
      if (endpoint_received_ < 0) return StrCat("no endpoint state on ", o_.endpoint_topic);
      if (joints_received_ < 0) return StrCat("no joint states on ", o_.joint_states_topic);
      for (const auto& n : o_.joint_names)
        if (!joints_.count(n)) return StrCat(o_.joint_states_topic, " has no joint '", n, "'");
      if (std::string why = cameras_->StartupProblem(); !why.empty()) return why;
      return gripper_->StartupProblem();
    };
    std::string why;
    while (!(why = missing()).empty() && WallNow() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (why.empty() && !ik_.waitForExistence(ros::Duration(std::max(0.1, end - WallNow()))))
      why = StrCat("IK service ", o_.ik_service, " not advertised (Intera ", VMPC_INTERA_VERSION, " expected)");
    VMPC_CHECK(why.empty(), "sawyer: ", why, " after ", o_.startup_timeout, " s; ROS_MASTER_URI=", MasterUri(),
               ". Check `rostopic list` on this machine and that the robot is on (sawyer.startup_timeout)");
    CheckSoftwareVersion();
    ReadNeutralPose();
  }

  /// The robot's Intera version (the parameter intera_sdk's robot_enable.py
  /// checks) must be the one this build's messages are for: another one's
  /// /robot/state or IK service would never answer.  A robot without the
  /// parameter is let through with a warning.
  void CheckSoftwareVersion() {
    std::string version;
    if (!ros::param::get(kVersionParameter, version)) {
      log_->warn("{} is not set on the master; cannot check that the robot runs Intera {}", kVersionParameter,
                 VMPC_INTERA_VERSION);
      return;
    }
    const std::string built = VMPC_INTERA_VERSION;
    const bool same = version.compare(0, built.size(), built) == 0 &&
                      (version.size() == built.size() || version[built.size()] == '.');
    VMPC_CHECK(same, "sawyer: the robot runs Intera ", version, " (", kVersionParameter, ") but vmpc was built for Intera ",
               built, ": rebuild with -DVMPC_INTERA_VERSION=5.2, 5.3 or 5.5, whichever the robot runs (its "
               "/robot/state message and IK service differ)");
  }

  void ReadNeutralPose() {
    if (o_.neutral_parameter.empty()) return;
    std::vector<double> q;
    if (!ros::param::get(o_.neutral_parameter, q)) {
      log_->info("{} is not set on the master: the neutral pose is sawyer.neutral_joints", o_.neutral_parameter);
      return;
    }
    VMPC_CHECK(q.size() == o_.joint_names.size(), "sawyer: ", o_.neutral_parameter, " has ", q.size(),
               " joint angles, expected ", o_.joint_names.size(), " (sawyer.joint_names); fix the robot's named poses "
               "or set sawyer.neutral_parameter = \"\" to use sawyer.neutral_joints");
    o_.neutral_joints = q;
    log_->info("neutral pose: the robot's {}", o_.neutral_parameter);
  }

  SawyerOptions o_;
  std::shared_ptr<spdlog::logger> log_ = Logger("sawyer");
  robot::GraspReflex reflex_;
  std::unique_ptr<ros::NodeHandle> nh_;
  ros::CallbackQueue queue_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
  std::unique_ptr<SawyerGripper> gripper_;
  std::unique_ptr<SawyerCameras> cameras_;
  ros::Subscriber endpoint_sub_, joints_sub_, state_sub_, collision_sub_;
  ros::Publisher command_pub_, enable_pub_, reset_pub_;
  ros::ServiceClient ik_;

  mutable std::mutex mu_;  ///< the arm's state below
  std::array<double, 3> position_{};
  std::array<double, 4> orientation_{1, 0, 0, 0};
  bool endpoint_valid_ = false;
  bool collision_ = false;
  double collision_received_ = -1;
  double endpoint_received_ = -1;
  std::map<std::string, double> joints_;
  double joints_received_ = -1;
  bool have_state_ = false, enabled_ = false, estop_ = false;
  // the streamed segment
  std::vector<std::vector<double>> path_;  ///< the streamed move's joints, path_[0] its start
  double segment_start_ = 0, segment_duration_ = 1e-3;

  std::atomic<bool> quit_{false};
  std::thread streamer_;
  Target commanded_{};
};

}  // namespace

void StartRos(const std::string& node_name) {
  static std::once_flag once;
  std::call_once(once, [&] {
    int argc = 0;
    ros::init(argc, nullptr, node_name, ros::init_options::NoSigintHandler | ros::init_options::AnonymousName);
  });
  VMPC_CHECK(ros::master::check(), "no ROS master at ROS_MASTER_URI=", MasterUri(),
             "; start it (roscore) or point ROS_MASTER_URI at the robot (e.g. http://sawyer.local:11311)");
  ros::start();
}

std::unique_ptr<robot::Robot> MakeSawyerRobot(const SawyerOptions& options) {
  return std::make_unique<SawyerRobot>(options);
}

}  // namespace vmpc::sawyer
