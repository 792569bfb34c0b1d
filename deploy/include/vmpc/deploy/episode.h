#pragma once
/// One closed-loop episode of visual MPC with retrying (docs/design.md sections 6–7):
/// at every real step the estimator finds the designated points again, and
/// at every macro-action (or every step) CEM replans with the predictor, from
/// a warm start.  RunEpisode is the loop; EpisodeRecorder (episode_recorder.h)
/// writes the episode folder:
///
///   steps.csv       per step: action, estimated points, λ, best cost,
///                   planning time and its split, (sim) true pixel distance
///   frames/NNN.png  the executed frames with the start-registered (red) and
///                   goal-registered (blue) estimates and the goal (green)
///   episode.mp4     the same frames as a video; strip.png: 9 of them in a 3×3 grid
///   plans/NNN.png   the best plan's predicted frames at a few replans
///   i0_<cam>.png    the first frame (I_0);  task.toml (+ images): the task used
///   result.json     final pixel distance per camera, success, (sim) cm
///
///   EpisodeRun run{robot, predictor, estimator, task, out_dir};
///   EpisodeResult r = RunEpisode(run, EpisodeOptions{});
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "vmpc/deploy/estimators.h"
#include "vmpc/deploy/predictor_cost.h"
#include "vmpc/planning/cem.h"

namespace vmpc::deploy {

struct EpisodeOptions {
  int steps = 50;                  ///< real steps (120 in the sim benchmark)
  bool replan_every_step = false;  ///< false: at every macro-action (the authors' code)
  double success_px = 15;          ///< at 48×64, first camera (docs/design.md section 9)
  /// Stop once the estimated distance has stayed under success_px in this
  /// many observations in a row (the first frame's included), before acting
  /// on the last of them; 0 = never stop early.
  int early_stop_steps = 0;
  planning::CemOptions cem;
  PredictorCostOptions cost;
  int plan_previews = 4;  ///< replans whose best predicted frames are saved
  bool write_frames = true;
  int picture_scale = 4;  ///< upscaling of saved frames
  std::uint64_t seed = 0;  ///< CEM and latent samples
  std::atomic<bool>* stop = nullptr;  ///< set (e.g. by Ctrl-C) to end after the current step
  /// Plan once from the first frame, write the plan (plans/000.png, plan.csv)
  /// and end without moving the arm (EpisodeEnd::kDryRun).
  bool dry_run = false;
  /// The benchmark's do-nothing row: zero actions every step, no planning.
  bool do_nothing = false;
};

/// The config's keys, once (vmpc/config/fields.h): deploy.* and the CEM's
/// and the cost's sections; the rest is set by the command (stop, dry run,
/// do-nothing).  The CEM's action bounds come from the robot.
template <class V>
void VisitFields(V& v, EpisodeOptions& o) {
  v("deploy.steps", o.steps);
  v("deploy.replan_every_step", o.replan_every_step);
  v("deploy.success_px", o.success_px);
  v("deploy.early_stop_steps", o.early_stop_steps);
  v("deploy.plan_previews", o.plan_previews);
  v("deploy.write_frames", o.write_frames);
  v("deploy.seed", o.seed);
  VisitFields(v, o.cem);
  VisitFields(v, o.cost);
}

struct EpisodeRun {
  robot::Robot* robot = nullptr;
  predictor::Predictor* predictor = nullptr;
  PointEstimator* estimator = nullptr;
  const task::Task* task = nullptr;
  /// The first observation (after the reset / the task's start scene): I_0.
  robot::Observation first;
  std::string out_dir;
  /// Simulation: the true pixels of the designated object, for the result;
  /// empty on a real robot (the result then uses the estimates).
  TruthFunction truth;
  /// Simulation: the object's true world position, for the distance in cm.
  std::function<std::array<double, 3>()> truth_position;
  std::array<double, 3> goal_position{};
};

/// How an episode ended.
enum class EpisodeEnd {
  kSteps,         ///< every step of deploy.steps was taken
  kEarlyStop,     ///< the estimate stayed under success_px in early_stop_steps frames in a row
  kInterrupted,   ///< the stop flag (Ctrl-C)
  kDryRun,        ///< planned once, the arm did not move
  kRobotStopped,  ///< the robot ended a step with a status other than ok (robot_status)
};

struct EpisodeResult {
  int steps = 0;
  EpisodeEnd end = EpisodeEnd::kSteps;
  robot::StepStatus robot_status = robot::StepStatus::kOk;  ///< with kRobotStopped
  /// "steps", "early_stop", "interrupted", "dry_run" or the robot's status
  /// name ("ik_failed", "stale_camera", ...): result.json's and episodes.csv's `end`.
  std::string EndName() const;
  std::vector<double> final_px;  ///< per camera: distance of the object to the goal point, px at 48×64
  bool final_px_true = false;    ///< from the simulator (true) or from the estimates
  bool success = false;          ///< final_px[0] < success_px
  double final_cm = -1;          ///< simulation only
  double start_cm = -1;
  double plan_seconds_mean = 0;  ///< per replan
  int replans = 0;
  /// Mean per replan: estimator, predictor, cost, the rest (sampling, refit).
  double estimate_s = 0, predict_s = 0, cost_s = 0, sampling_s = 0;
  std::string ToJson() const;
};

/// @throws vmpc::Error on a missing part or mismatched shapes; robot step
/// failures end the episode with their status (not an exception).
EpisodeResult RunEpisode(const EpisodeRun& run, const EpisodeOptions& options);

}  // namespace vmpc::deploy
