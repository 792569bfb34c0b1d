#include "vmpc/deploy/episode.h"

#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include "vmpc/core/clock.h"
#include "vmpc/core/error.h"
#include "vmpc/core/log.h"
#include "vmpc/core/random.h"
#include "vmpc/core/text.h"
#include "vmpc/deploy/episode_recorder.h"

namespace vmpc::deploy {
namespace {


/// The episode's CEM options: the config's, seeded from the episode, in the
/// robot's action space (one source: robot.workspace()).
planning::CemOptions CemOptionsFor(const EpisodeRun& run, const EpisodeOptions& o) {
  planning::CemOptions c = o.cem;
  c.seed = DeriveSeed(o.seed, {0xce});
  const robot::Workspace& ws = run.robot->workspace();
  c.action_low.assign(ws.action_low.begin(), ws.action_low.end());
  c.action_high.assign(ws.action_high.begin(), ws.action_high.end());
  return c;
}

/// The planner of an episode: CEM in the robot's action space over the
/// predictor's rollouts, warm-started from its last plan, and the time it took.
class Replanner {
 public:
  Replanner(const EpisodeRun& run, const EpisodeOptions& o)
      : o_(o), cem_options_(CemOptionsFor(run, o)), cem_(cem_options_), cost_(*run.predictor, cem_options_, o.cost) {}

  /// A new plan from the last two frames and the estimates at step t.
  void Plan(int t, const at::Tensor& prev, const at::Tensor& now, const robot::Observation& obs, const Estimates& e,
            StepTiming& timing) {
    if (t > 0) o_.replan_every_step ? cem_.ShiftWarmStartByStep() : cem_.ShiftWarmStart();
    cost_.Set(torch::stack({prev, now}), obs.state, e, DeriveSeed(o_.seed, {static_cast<std::uint64_t>(t)}));
    cost_.timings().Clear();
    const auto t0 = SteadyClock::now();
    best_ = cem_.Plan(cost_);
    timing.plan_s = SecondsSince(t0);
    timing.predict_s = cost_.timings().predict;
    timing.cost_s = cost_.timings().cost;
    timing.best_cost = best_.best_cost;
    plan_ = cem_.Expand(best_.best);
    const std::vector<double> promise = cost_.PlanDistances(best_.best);
    timing.expected_px = promise.front();
    timing.promised_next_px = promise[1];
    timing.promised_end_px = promise.back();
    ++replans;
    plan_total += timing.plan_s;
    predict_total += timing.predict_s;
    cost_total += timing.cost_s;
  }
  /// The best plan's rollout (the plan previews).
  predictor::PredictorOutput BestRollout() { return cost_.Rollout(best_.best); }
  /// Row `i` of the expanded plan (one action per real step).
  robot::Action Action(int i) const { return {plan_(i, 0), plan_(i, 1), plan_(i, 2), plan_(i, 3)}; }
  const Eigen::MatrixXd& plan() const { return plan_; }
  int repeat() const { return cem_options_.repeat; }

  int replans = 0;
  double plan_total = 0, predict_total = 0, cost_total = 0;

 private:
  const EpisodeOptions& o_;
  const planning::CemOptions cem_options_;
  planning::CemPlanner cem_;
  PredictorCost cost_;
  planning::CemResult best_;
  Eigen::MatrixXd plan_;
};

/// The distances the episode ended at (the simulator's where there is one,
/// else the estimates'), success, and the timings as means.
void Conclude(const EpisodeRun& run, const EpisodeOptions& o, const robot::Observation& obs, const Estimates& last,
              const Replanner& planner, double est_total, EpisodeResult& res) {
  const task::Task& task = *run.task;
  const int V = static_cast<int>(task.cameras.size());
  if (run.truth) {
    const auto truth = run.truth(obs);
    for (int v = 0; v < V; ++v) {
      const Point& g = task.cameras[v].goal_points[0];
      res.final_px.push_back(std::hypot(truth[v][0][0] - g[0], truth[v][0][1] - g[1]));
    }
    res.final_px_true = true;
  } else {
    for (int v = 0; v < V; ++v) res.final_px.push_back(EstimatedDistance(last, v));
  }
  if (run.truth_position) {
    const auto p = run.truth_position();
    res.final_cm = 100 * std::hypot(p[0] - run.goal_position[0], p[1] - run.goal_position[1]);
  }
  if (task.sim.present) res.start_cm = 100 * task.sim.distance();
  res.success = res.final_px[0] < o.success_px;
  res.replans = planner.replans;
  if (res.replans > 0) {
    res.plan_seconds_mean = planner.plan_total / res.replans;
    res.predict_s = planner.predict_total / res.replans;
    res.cost_s = planner.cost_total / res.replans;
    res.sampling_s = std::max(0.0, res.plan_seconds_mean - res.predict_s - res.cost_s);
  }
  res.estimate_s = res.steps > 0 ? est_total / res.steps : 0;
}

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
  VMPC_CHECK(run.first.cameras.size() == task.cameras.size(), "deploy: the first observation has ",
             run.first.cameras.size(), " cameras, the task ", task.cameras.size());
  auto log = Logger("deploy");
  EpisodeRecorder record(run.out_dir, task, o, static_cast<bool>(run.truth));

  PointEstimator& est = *run.estimator;
  est.Begin(run.first, task);
  Replanner planner(run, o);
  const int R = planner.repeat();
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
  int plan_pos = 0, under = 0;  // under: estimates in a row under success_px, the current one included
  std::optional<Estimates> last;
  double est_total = 0, est_s = 0;

  for (int t = 0; t < o.steps; ++t) {
    if (o.stop && o.stop->load()) {
      res.end = EpisodeEnd::kInterrupted;
      break;
    }
    // retrying: where the object is now, at every real step
    if (t > 0) {
      const auto t0 = SteadyClock::now();
      e = est.Estimate(obs);
      est_s = SecondsSince(t0);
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
      planner.Plan(t, prev, now, obs, e, timing);
      plan_pos = 0;
      if (record.WantsPreview()) record.Preview(t, obs, planner.BestRollout(), e, R);
      log->info("step {}/{}: replanned in {:.2f} s (predict {:.2f}, cost {:.2f}), best cost {:.1f}, estimated "
                "distance {:.1f} px", t + 1, o.steps, timing.plan_s, timing.predict_s, timing.cost_s,
                timing.best_cost, EstimatedDistance(e, 0));
    }
    const robot::Action action = o.do_nothing ? robot::Action{0, 0, 0, 0} : planner.Action(plan_pos++);
    record.Step(t, obs, e, action, timing, true_px(obs));  // the frame the estimate was made at
    if (o.dry_run) {
      record.Plan(planner.plan());
      res.end = EpisodeEnd::kDryRun;
      log->info("dry run: planned {} actions (plan.csv, plans/000.png); the arm did not move", planner.plan().rows());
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
  Conclude(run, o, obs, *last, planner, est_total, res);
  record.Finish(obs, *last, res);
  log->info("episode: {} steps ({}), final distance {:.1f} px{} ({}), {}", res.steps, res.EndName(), res.final_px[0],
            res.final_cm >= 0 ? Fixed(res.final_cm, 1).insert(0, " / ").append(" cm") : std::string(),
            res.final_px_true ? "simulator" : "estimated", res.success ? "success" : "failure");
  return res;
}

}  // namespace vmpc::deploy
