#include "deploy_config.h"

#include <cmath>

#include "vmpc/core/error.h"
#include "vmpc/sim/sim_predictor.h"
#include "vmpc/sim/sim_robot.h"

namespace vmpc::app {

deploy::RunnerOptions ReadRunnerOptions(ConfigReader& cfg) {
  deploy::RunnerOptions r;
  deploy::EpisodeOptions& e = r.episode;
  e.steps = cfg.Get("deploy.steps", e.steps);
  e.replan_every_step = cfg.Get("deploy.replan_every_step", e.replan_every_step);
  e.success_px = cfg.Get("deploy.success_px", e.success_px);
  VMPC_CHECK(std::isfinite(e.success_px) && e.success_px > 0, cfg.source(),
             ": deploy.success_px must be a positive number of pixels, got ", e.success_px);
  e.early_stop_steps = cfg.Get("deploy.early_stop_steps", e.early_stop_steps);
  e.plan_previews = cfg.Get("deploy.plan_previews", e.plan_previews);
  e.write_frames = cfg.Get("deploy.write_frames", e.write_frames);
  e.seed = static_cast<std::uint64_t>(cfg.Get<std::int64_t>("deploy.seed", 0));
  VMPC_CHECK(e.steps > 0, cfg.source(), ": deploy.steps must be > 0, got ", e.steps);

  planning::CemOptions& c = e.cem;
  c.macro_actions = cfg.Get("cem.macro_actions", c.macro_actions);
  c.repeat = cfg.Get("cem.repeat", c.repeat);
  std::vector<std::int64_t> samples(c.samples.begin(), c.samples.end());
  samples = cfg.Get("cem.samples", samples);
  c.samples.assign(samples.begin(), samples.end());
  c.elite_fraction = cfg.Get("cem.elite_fraction", c.elite_fraction);
  c.full_covariance = cfg.Get("cem.full_covariance", c.full_covariance);
  c.ridge = cfg.Get("cem.ridge", c.ridge);
  c.initial_std = cfg.Get("cem.initial_std", c.initial_std);
  c.redraw_out_of_bounds = cfg.Get("cem.redraw_out_of_bounds", c.redraw_out_of_bounds);
  c.warm_start_std_scale = cfg.Get("cem.warm_start_std_scale", c.warm_start_std_scale);
  planning::CemPlanner check(c);  // validates, naming the option

  e.cost.final_step_weight = cfg.Get("cost.final_step_weight", e.cost.final_step_weight);
  e.cost.batch = cfg.Get("cost.batch", e.cost.batch);
  r.registration.epsilon = cfg.Get("registration.epsilon", r.registration.epsilon);
  r.registration.patch = cfg.Get("registration.patch", r.registration.patch);
  r.tracker.box = cfg.Get("tracker.box", r.tracker.box);
  r.tracker.upscale = cfg.Get("tracker.upscale", r.tracker.upscale);
  return r;
}

task::Task ResolveTask(robot::Robot& robot, const std::string& task_file, const std::optional<std::int64_t>& seed,
                       const std::string& task_set, double success_px) {
  VMPC_CHECK(task_file.empty() != !seed.has_value(),
             "give either --task FILE or --task-seed S (with --task-set long|short), not ",
             task_file.empty() ? "neither" : "both");
  if (!task_file.empty()) return task::ReadTask(task_file);
  VMPC_CHECK(*seed >= 0, "--task-seed must be >= 0, got ", *seed);
  return task::GenerateSimTask(robot, static_cast<std::uint64_t>(*seed), task::TaskSetByName(task_set, success_px));
}

bool IsSimPredictor(const std::string& predictor) { return predictor == "sim"; }

deploy::Models LoadModelsFor(const std::string& predictor, const std::string& registration_dir, c10::Device device,
                             const robot::Robot& robot, int sim_workers) {
  if (!IsSimPredictor(predictor)) return deploy::LoadModels(predictor, registration_dir, device, robot);
  VMPC_CHECK(sim::AsSimWorld(robot) != nullptr, "--predictor sim runs the simulator as the model; it needs --robot sim, "
             "not --robot ", robot.name(), " (give a predictor run folder)");
  deploy::Models m = deploy::LoadModels("", registration_dir, device, robot);
  m.predictor = std::make_shared<sim::SimPredictor>(robot, sim::SimPredictorOptions{sim_workers});
  return m;
}

}  // namespace vmpc::app
