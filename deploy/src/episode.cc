#include "vmpc/deploy/episode.h"

#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/core/log.h"
#include "vmpc/core/random.h"
#include "vmpc/flow/warp.h"
#include "vmpc/viz/image.h"

namespace vmpc::deploy {
namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr std::array<std::uint8_t, 3> kRed{230, 30, 30}, kBlue{40, 90, 255}, kGreen{30, 220, 60};

viz::Image ToImage(const at::Tensor& chw) {
  const at::Tensor t = chw.detach().to(torch::kCPU).clamp(0, 1).mul(255).round().to(torch::kUInt8).permute({1, 2, 0})
                           .contiguous();
  return viz::Image::FromRgb(static_cast<int>(t.size(0)), static_cast<int>(t.size(1)), t.data_ptr<std::uint8_t>());
}

viz::Image Upscale(const viz::Image& im, int s) {
  viz::TileOptions o;
  o.scale = s;
  o.pad = 0;
  return viz::Tile({{im}}, o);
}

void Mark(viz::Image& im, const Point& p, int s, std::array<std::uint8_t, 3> rgb) {
  viz::DrawMarker(im, p[0] * s + (s - 1) / 2.0, p[1] * s + (s - 1) / 2.0, rgb, std::max(2, s));
}

/// The λ-weighted distance of camera v's estimates to their goals, px.
double EstimatedDistance(const Estimates& e, int v) {
  const auto w = e.weights.to(torch::kFloat64).contiguous();
  const auto g = e.goals.to(torch::kFloat64).contiguous();
  auto wa = w.accessor<double, 2>();
  auto ga = g.accessor<double, 3>();
  double sum = 0, wsum = 0;
  for (size_t k = 0; k < e.points[v].size(); ++k) {
    sum += wa[v][k] * std::hypot(e.points[v][k][0] - ga[v][k][0], e.points[v][k][1] - ga[v][k][1]);
    wsum += wa[v][k];
  }
  return wsum > 0 ? sum / wsum : 0;
}

std::string Fixed(double x, int digits = 3) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, x);
  return buf;
}

}  // namespace

std::string EpisodeResult::ToJson() const {
  std::ostringstream os;
  os << "{\n  \"steps\": " << steps << ",\n  \"end\": \"" << end << "\",\n  \"final_px\": [";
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
  namespace fs = std::filesystem;
  const std::string out = run.out_dir;
  MakeDirs(out);
  if (o.write_frames) {
    MakeDirs(out + "/frames");
    MakeDirs(out + "/plans");
  }
  for (int v = 0; v < V; ++v) viz::WritePng(out + "/i0_" + task.cameras[v].name + ".png", run.first.cameras[v].image);
  task::WriteTask(out + "/task.toml", task);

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
  const int R = cem_options.repeat, T = cost.horizon(), s = o.picture_scale;

  // steps.csv header
  const Estimates first_est = est.Estimate(run.first);
  const int K = static_cast<int>(first_est.labels.size());
  std::ostringstream csv;
  csv << "step,dx,dy,dz,dyaw,replanned,best_cost,plan_s,estimate_s,predict_s,cost_s,est_dist_px";
  for (int v = 0; v < V; ++v)
    for (int k = 0; k < K; ++k) {
      const std::string p = task.cameras[v].name + "_" + first_est.labels[k];
      csv << "," << p << "_x," << p << "_y," << p << "_lambda";
    }
  if (run.truth) csv << ",true_px";
  csv << "\n";

  EpisodeResult res;
  res.end = "steps";
  robot::Observation obs = run.first;
  at::Tensor prev = ObservationTensor(obs), now = prev;
  Eigen::MatrixXd plan;
  int plan_pos = 0, under = 0, previews = 0;
  double plan_total = 0, est_total = 0, predict_total = 0, cost_total = 0;
  std::vector<viz::Image> video;
  Estimates e = first_est;
  double est_s = 0;
  auto picture = [&](const robot::Observation& ob, const Estimates& en) {
    std::vector<viz::Image> row;
    for (int v = 0; v < V; ++v) {
      viz::Image im = Upscale(ob.cameras[v].image, s);
      for (const Point& g : task.cameras[v].goal_points) Mark(im, g, s, kGreen);
      for (int k = 0; k < K; ++k) Mark(im, en.points[v][k], s, en.labels[k].rfind("goal", 0) == 0 ? kBlue : kRed);
      row.push_back(std::move(im));
    }
    viz::TileOptions to;
    to.pad = 2;
    return viz::Tile({row}, to);
  };

  for (int t = 0; t < o.steps; ++t) {
    if (o.stop && o.stop->load()) {
      res.end = "interrupted";
      break;
    }
    if (t > 0) {
      const auto t0 = Clock::now();
      e = est.Estimate(obs);
      est_s = Since(t0);
    }
    est_total += est_s;
    const bool replan = !o.do_nothing && (t == 0 || o.replan_every_step || plan_pos >= R);
    double plan_s = 0, best_cost = std::nan("");
    CostTimings split;
    if (replan) {
      if (t > 0) o.replan_every_step ? cem.ShiftWarmStartByStep() : cem.ShiftWarmStart();
      cost.Set(torch::stack({prev, now}), obs.state, e, DeriveSeed(o.seed, {static_cast<std::uint64_t>(t)}));
      cost.timings().Clear();
      const auto t0 = Clock::now();
      const planning::CemResult pr = cem.Plan(cost);
      plan_s = Since(t0);
      split = cost.timings();
      best_cost = pr.best_cost;
      plan = cem.Expand(pr.best);
      plan_pos = 0;
      ++res.replans;
      plan_total += plan_s;
      predict_total += split.predict;
      cost_total += split.cost;
      if (o.write_frames && previews < o.plan_previews) {
        // the best plan's predicted frames, every third step, with the expected positions
        const predictor::PredictorOutput ro = cost.Rollout(pr.best);
        std::vector<std::vector<viz::Image>> rows;
        for (int v = 0; v < V; ++v) {
          std::vector<viz::Image> row{Upscale(obs.cameras[v].image, 2)};
          for (int tau = R - 1; tau < T; tau += R) {
            viz::Image im = Upscale(ToImage(ro.frames[tau][v]), 2);
            if (ro.distributions.defined()) {
              const at::Tensor m = flow::ExpectedPosition(ro.distributions[tau][v]);  // [K, 2]
              for (int k = 0; k < K; ++k)
                Mark(im, {m[k][0].item<double>(), m[k][1].item<double>()}, 2,
                     e.labels[k].rfind("goal", 0) == 0 ? kBlue : kRed);
            }
            for (const Point& g : task.cameras[v].goal_points) Mark(im, g, 2, kGreen);
            row.push_back(std::move(im));
          }
          rows.push_back(std::move(row));
        }
        char name[64];
        std::snprintf(name, sizeof(name), "/plans/%03d.png", t);
        viz::WritePng(out + name, viz::Tile(rows));
        ++previews;
      }
      log->info("step {}/{}: replanned in {:.2f} s (predict {:.2f}, cost {:.2f}), best cost {:.1f}, estimated "
                "distance {:.1f} px", t + 1, o.steps, plan_s, split.predict, split.cost, best_cost,
                EstimatedDistance(e, 0));
    }
    robot::Action action{0, 0, 0, 0};
    if (!o.do_nothing) {
      const Eigen::RowVectorXd a_row = plan.row(plan_pos++);
      action = {a_row[0], a_row[1], a_row[2], a_row[3]};
    }

    // the frame the estimate was made at, annotated
    const double est_dist = EstimatedDistance(e, 0);
    if (o.write_frames) {
      viz::Image pic = picture(obs, e);
      char name[64];
      std::snprintf(name, sizeof(name), "/frames/%03d.png", t);
      viz::WritePng(out + name, pic);
      video.push_back(std::move(pic));
    }
    csv << t << "," << Fixed(action[0], 5) << "," << Fixed(action[1], 5) << "," << Fixed(action[2], 5) << ","
        << Fixed(action[3], 5) << "," << (replan ? 1 : 0) << "," << (replan ? Fixed(best_cost) : "") << ","
        << Fixed(plan_s, 4) << "," << Fixed(est_s, 4) << "," << Fixed(split.predict, 4) << ","
        << Fixed(split.cost, 4) << "," << Fixed(est_dist);
    const auto w = e.weights.to(torch::kFloat64).contiguous();
    for (int v = 0; v < V; ++v)
      for (int k = 0; k < K; ++k)
        csv << "," << Fixed(e.points[v][k][0]) << "," << Fixed(e.points[v][k][1]) << ","
            << Fixed(w[v][k].item<double>(), 4);
    if (run.truth) {
      const auto truth = run.truth(obs);
      const Point& g = task.cameras[0].goal_points[0];
      csv << "," << Fixed(std::hypot(truth[0][0][0] - g[0], truth[0][0][1] - g[1]));
    }
    csv << "\n";

    if (o.dry_run) {
      std::ostringstream pc;
      pc << "step,dx,dy,dz,dyaw\n";
      for (Eigen::Index i = 0; i < plan.rows(); ++i)
        pc << i << "," << Fixed(plan(i, 0), 5) << "," << Fixed(plan(i, 1), 5) << "," << Fixed(plan(i, 2), 5) << ","
           << Fixed(plan(i, 3), 5) << "\n";
      WriteTextFile(out + "/plan.csv", pc.str());
      res.end = "dry_run";
      log->info("dry run: planned {} actions (plan.csv, plans/000.png); the arm did not move", plan.rows());
      break;
    }
    const robot::StepResult r = run.robot->Step(action);
    res.steps = t + 1;
    prev = now;
    obs = r.observation;
    now = ObservationTensor(obs);
    if (r.status != robot::StepStatus::kOk) {
      res.end = robot::StatusName(r.status);
      log->warn("step {}: the robot reported {} ({}); the episode ends", t + 1, res.end, r.detail);
      break;
    }
    est.Executed(action, obs);
    under = est_dist < o.success_px ? under + 1 : 0;
    if (o.early_stop_steps > 0 && under >= o.early_stop_steps) {
      res.end = "early_stop";
      break;
    }
  }

  // the end: one more estimate on the final frame, and the truth where there is one
  const Estimates last = est.Estimate(obs);
  if (o.write_frames) {
    viz::Image pic = picture(obs, last);
    viz::WritePng(out + "/frames/final.png", pic);
    video.push_back(pic);
    viz::WriteVideo(out + "/episode.mp4", video, 5.0, 1);
    // the episode at a glance: 9 evenly spaced frames (the last included), 3 per row
    std::vector<std::vector<viz::Image>> rows;
    const size_t n = video.size(), picks = std::min<size_t>(n, 9);
    for (size_t i = 0; i < picks; ++i) {
      if (i % 3 == 0) rows.emplace_back();
      rows.back().push_back(video[picks == 1 ? 0 : i * (n - 1) / (picks - 1)]);
    }
    viz::TileOptions grid;
    grid.pad = 6;
    viz::WritePng(out + "/strip.png", viz::Tile(rows, grid));
  }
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
  if (res.replans > 0) {
    res.plan_seconds_mean = plan_total / res.replans;
    res.predict_s = predict_total / res.replans;
    res.cost_s = cost_total / res.replans;
    res.sampling_s = std::max(0.0, res.plan_seconds_mean - res.predict_s - res.cost_s);
  }
  res.estimate_s = res.steps > 0 ? est_total / res.steps : 0;
  WriteTextFile(out + "/steps.csv", csv.str());
  WriteTextFile(out + "/result.json", res.ToJson());
  log->info("episode: {} steps ({}), final distance {:.1f} px{} ({}), {}", res.steps, res.end, res.final_px[0],
            res.final_cm >= 0 ? Fixed(res.final_cm, 1).insert(0, " / ").append(" cm") : std::string(),
            res.final_px_true ? "simulator" : "estimated", res.success ? "success" : "failure");
  return res;
}

}  // namespace vmpc::deploy
