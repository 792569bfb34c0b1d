#include "vmpc/deploy/episode.h"

#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include "vmpc/core/error.h"
#include "vmpc/core/log.h"
#include "vmpc/core/random.h"
#include "vmpc/core/text.h"
#include "vmpc/deploy/episode_recorder.h"

namespace vmpc::deploy {
namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

std::string EpisodeResult::EndName() const {
  switch (end) {
    case EpisodeEnd::kSteps: return "steps";
    case EpisodeEnd::kEarlyStop: return "early_stop";
    case EpisodeEnd::kInterrupted: return "interrupted";
    case EpisodeEnd::kDryRun: return "dry_run";
    case EpisodeEnd::kRobotStopped: return robot::StatusName(robot_status);
  }
  return "steps";
}

std::string EpisodeResult::ToJson() const {
  std::ostringstream os;
  os << "{\n  \"steps\": " << steps << ",\n  \"end\": \"" << EndName() << "\",\n  \"final_px\": [";
  for (size_t i = 0; i < final_px.size(); ++i) os << (i ? ", " : "") << Fixed(final_px[i]);
  os << "],\n  \"final_px_source\": \"" << (final_px_true ? "simulator" : "estimate") << "\",\n  \"success\": "
     << (success ? "true" : "false") << ",\n  \"final_cm\": " << (final_cm >= 0 ? Fixed(final_cm) : "null")
     << ",\n  \"start_cm\": " << (start_cm >= 0 ? Fixed(start_cm) : "null") << ",\n  \"replans\": " << replans
     << ",\n  \"plan_seconds_mean\": " << Fixed(plan_seconds_mean) << ",\n  \"plan_split_seconds\": {\"estimate\": "
     << Fixed(estimate_s, 4) << ", \"predict\": " << Fixed(predict_s, 4) << ", \"cost\": " << Fixed(cost_s, 4)
     << ", \"sampling\": " << Fixed(sampling_s, 4) << "}\n}\n";
  return os.str();
}

EpisodeResult RunEpisode(const EpisodeRun& run, const EpisodeOptions& o) {
  VMPC_CHECK(run.robot && run.predictor && run.estimator && run.task, "deploy: the episode needs a robot, a "
             "predictor, an estimator and a task");
  VMPC_CHECK(o.steps > 0, "deploy.steps must be > 0, got ", o.steps);
  const task::Task& task = *run.task;
  const int V = static_cast<int>(task.cameras.size());
  VMPC_CHECK(static_cast<int>(run.first.cameras.size()) == V, "deploy: the first observation has ",
             run.first.cameras.size(), " cameras, the task ", V);
  auto log = Logger("deploy");
  EpisodeRecorder record(run.out_dir, task, o, static_cast<bool>(run.truth));

  PointEstimator& est = *run.estimator;
  est.Begin(run.first, task);
  planning::CemOptions cem_options = o.cem;
  cem_options.seed = DeriveSeed(o.seed, {0xce});
  // the planner samples in the robot's action space: one source, robot.workspace()
  const robot::Workspace& ws = run.robot->workspace();
  cem_options.action_low.assign(ws.action_low.begin(), ws.action_low.end());
  cem_options.action_high.assign(ws.action_high.begin(), ws.action_high.end());
  planning::CemPlanner cem(cem_options);
  PredictorCost cost(*run.predictor, cem_options, o.cost);
  const int R = cem_options.repeat;
  // the true distance to the goal in the first camera, px (simulation)
  auto true_px = [&](const robot::Observation& ob) -> std::optional<double> {
    if (!run.truth) return std::nullopt;
    const auto truth = run.truth(ob);
    const Point& g = task.cameras[0].goal_points[0];
    return std::hypot(truth[0][0][0] - g[0], truth[0][0][1] - g[1]);
  };

  Estimates e = est.Estimate(run.first);
  record.Begin(run.first, e);
  EpisodeResult res;
  robot::Observation obs = run.first;
  at::Tensor prev = ObservationTensor(obs), now = prev;
  Eigen::MatrixXd plan;
  int plan_pos = 0, under = 0;  // under: estimates in a row under success_px, the current one included
  std::optional<Estimates> last;
  double plan_total = 0, est_total = 0, predict_total = 0, cost_total = 0, est_s = 0;

  for (int t = 0; t < o.steps; ++t) {
    if (o.stop && o.stop->load()) {
      res.end = EpisodeEnd::kInterrupted;
      break;
    }
    // retrying: where the object is now, at every real step
    if (t > 0) {
      const auto t0 = Clock::now();
      e = est.Estimate(obs);
      est_s = Since(t0);
    }
    est_total += est_s;
    // the early stop is decided on the frame the arm would act from, so that
    // no action follows the estimates that ended the episode
    under = EstimatedDistance(e, 0) < o.success_px ? under + 1 : 0;
    if (o.early_stop_steps > 0 && under >= o.early_stop_steps) {
      res.end = EpisodeEnd::kEarlyStop;
      last = e;
      break;
    }
    StepTiming timing;
    timing.estimate_s = est_s;
    timing.replanned = !o.do_nothing && (t == 0 || o.replan_every_step || plan_pos >= R);
    if (timing.replanned) {
      // CEM over the predictor's rollouts from the last two frames, warm-started from the last plan
      if (t > 0) o.replan_every_step ? cem.ShiftWarmStartByStep() : cem.ShiftWarmStart();
      cost.Set(torch::stack({prev, now}), obs.state, e, DeriveSeed(o.seed, {static_cast<std::uint64_t>(t)}));
      cost.timings().Clear();
      const auto t0 = Clock::now();
      const planning::CemResult pr = cem.Plan(cost);
      timing.plan_s = Since(t0);
      timing.predict_s = cost.timings().predict;
      timing.cost_s = cost.timings().cost;
      timing.best_cost = pr.best_cost;
      plan = cem.Expand(pr.best);
      plan_pos = 0;
      ++res.replans;
      plan_total += timing.plan_s;
      predict_total += timing.predict_s;
      cost_total += timing.cost_s;
      if (record.WantsPreview()) record.Preview(t, obs, cost.Rollout(pr.best), e, R);
      log->info("step {}/{}: replanned in {:.2f} s (predict {:.2f}, cost {:.2f}), best cost {:.1f}, estimated "
                "distance {:.1f} px", t + 1, o.steps, timing.plan_s, timing.predict_s, timing.cost_s,
                timing.best_cost, EstimatedDistance(e, 0));
    }
    robot::Action action{0, 0, 0, 0};
    if (!o.do_nothing) {
      const Eigen::RowVectorXd a_row = plan.row(plan_pos++);
      action = {a_row[0], a_row[1], a_row[2], a_row[3]};
    }
    record.Step(t, obs, e, action, timing, true_px(obs));  // the frame the estimate was made at
    if (o.dry_run) {
      record.Plan(plan);
      res.end = EpisodeEnd::kDryRun;
      log->info("dry run: planned {} actions (plan.csv, plans/000.png); the arm did not move", plan.rows());
      break;
    }
    const robot::StepResult r = run.robot->Step(action);
    res.steps = t + 1;
    prev = now;
    obs = r.observation;
    now = ObservationTensor(obs);
    if (r.status != robot::StepStatus::kOk) {
      res.end = EpisodeEnd::kRobotStopped;
      res.robot_status = r.status;
      log->warn("step {}: the robot reported {} ({}); the episode ends", t + 1, res.EndName(), r.detail);
      break;
    }
    est.Executed(action, obs);
  }

  // the end: the estimate on the final frame (made already when it stopped the
  // episode), and the truth where there is one
  if (!last) last = est.Estimate(obs);
  if (run.truth) {
    const auto truth = run.truth(obs);
    for (int v = 0; v < V; ++v) {
      const Point& g = task.cameras[v].goal_points[0];
      res.final_px.push_back(std::hypot(truth[v][0][0] - g[0], truth[v][0][1] - g[1]));
    }
    res.final_px_true = true;
  } else {
    for (int v = 0; v < V; ++v) res.final_px.push_back(EstimatedDistance(*last, v));
  }
  if (run.truth_position) {
    const auto p = run.truth_position();
    res.final_cm = 100 * std::hypot(p[0] - run.goal_position[0], p[1] - run.goal_position[1]);
  }
  if (task.sim.present) res.start_cm = 100 * task.sim.distance();
  res.success = res.final_px[0] < o.success_px;
  if (res.replans > 0) {
    res.plan_seconds_mean = plan_total / res.replans;
    res.predict_s = predict_total / res.replans;
    res.cost_s = cost_total / res.replans;
    res.sampling_s = std::max(0.0, res.plan_seconds_mean - res.predict_s - res.cost_s);
  }
  res.estimate_s = res.steps > 0 ? est_total / res.steps : 0;
  record.Finish(obs, *last, res);
  log->info("episode: {} steps ({}), final distance {:.1f} px{} ({}), {}", res.steps, res.EndName(), res.final_px[0],
            res.final_cm >= 0 ? Fixed(res.final_cm, 1).insert(0, " / ").append(" cm") : std::string(),
            res.final_px_true ? "simulator" : "estimated", res.success ? "success" : "failure");
  return res;
}

}  // namespace vmpc::deploy
