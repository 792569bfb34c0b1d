#include "deploy_config.h"

#include "sim_config.h"

#include <cmath>

#include "vmpc/config/fields.h"
#include "vmpc/core/error.h"
#include "vmpc/deploy/sim_predictor.h"
#include "vmpc/sim/sim_robot.h"

namespace vmpc::app {

deploy::RunnerOptions ReadRunnerOptions(ConfigReader& cfg) {
  deploy::RunnerOptions r;
  ReadFields(cfg, r);
  const deploy::EpisodeOptions& e = r.episode;
  VMPC_CHECK(std::isfinite(e.success_px) && e.success_px > 0, cfg.source(),
             ": deploy.success_px must be a positive number of pixels, got ", e.success_px);
  VMPC_CHECK(e.steps > 0, cfg.source(), ": deploy.steps must be > 0, got ", e.steps);
  planning::ValidateCemOptions(e.cem);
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

void AddModelFlags(CLI::App* cmd, CommonFlags& common, std::string& predictor, std::string& registration) {
  cmd->add_option("--predictor", predictor, "predictor run folder (vmpc train-predictor --out); several, "
                  "comma-separated: their ensemble (the mean of their predictions); or sim: the simulator as the model "
                  "(the upper bound; sim only)")->required();
  cmd->add_option("--registration", registration, "registration run folder (needed by the registration cost)");
  AddKeyFlag<std::string>(cmd, common, "--device", "deploy.device", "cpu or cuda");
  AddKeyFlag<int>(cmd, common, "--steps", "deploy.steps", "real steps per episode");
}

bool IsSimPredictor(const std::string& predictor) { return predictor == "sim"; }

void CheckModelsScene(const RobotSetup& setup, const std::string& config_source, const std::string& predictor,
                      const std::string& registration_dir) {
  if (!predictor.empty() && !IsSimPredictor(predictor))
    for (const std::string& dir : deploy::PredictorRunDirs(predictor))
      CheckRunScene(setup.scene, config_source, dir, "predictor run");
  if (!registration_dir.empty()) CheckRunScene(setup.scene, config_source, registration_dir, "registration run");
}

deploy::Models LoadModelsFor(const std::string& predictor, const std::string& registration_dir, c10::Device device,
                             const robot::Robot& robot, int sim_workers) {
  if (!IsSimPredictor(predictor)) return deploy::LoadModels(predictor, registration_dir, device, robot);
  VMPC_CHECK(sim::AsSimWorld(robot) != nullptr, "--predictor sim runs the simulator as the model; it needs --robot sim, "
             "not --robot ", robot.name(), " (give a predictor run folder)");
  deploy::Models m = deploy::LoadModels("", registration_dir, device, robot);
  m.predictor = std::make_shared<deploy::SimPredictor>(robot, deploy::SimPredictorOptions{sim_workers});
  return m;
}

}  // namespace vmpc::app
