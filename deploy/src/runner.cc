#include "vmpc/deploy/runner.h"

#include <cmath>

#include "vmpc/core/error.h"
#include "vmpc/core/random.h"
#include "vmpc/predictor/learned_predictor.h"
#include "vmpc/registration/learned_registration.h"

namespace vmpc::deploy {
namespace {

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

const std::vector<std::string>& CostNames() {
  static const std::vector<std::string> names = {"registration", "propagation", "tracker", "oracle", "do-nothing"};
  return names;
}

void CheckCostName(const std::string& name) {
  for (const auto& n : CostNames())
    if (n == name) return;
  Fail("--cost '", name, "' is not a cost; valid costs are: ", Join(CostNames()));
}

void CheckModelMatchesRobot(const ModelSpec& m, const robot::Robot& robot) {
  const auto cams = robot.camera_names();
  VMPC_CHECK(m.cameras == cams, m.what, " was trained on cameras [", Join(m.cameras), "] but the robot has [",
             Join(cams), "]; train on data from this robot's cameras");
  VMPC_CHECK(m.image_height == robot.image_height() && m.image_width == robot.image_width(), m.what,
             " was trained on ", m.image_height, "x", m.image_width, " images but the robot gives ",
             robot.image_height(), "x", robot.image_width());
  if (!m.has_actions) return;
  const robot::Workspace& ws = robot.workspace();
  const char* names[] = {"dx", "dy", "dz", "dyaw"};
  for (int k = 0; k < 4; ++k)
    VMPC_CHECK(std::abs(m.action_low[k] - ws.action_low[k]) < 1e-5 && std::abs(m.action_high[k] - ws.action_high[k]) < 1e-5,
               m.what, " was trained with ", names[k], " in [", m.action_low[k], ", ", m.action_high[k],
               "] but the robot's action space has [", ws.action_low[k], ", ", ws.action_high[k],
               "]; use the workspace the data were collected with");
}

Models LoadModels(const std::string& predictor_dir, const std::string& registration_dir, c10::Device device,
                  const robot::Robot& robot) {
  Models m;
  if (!predictor_dir.empty()) {
    auto p = predictor::LearnedPredictor::Load(predictor_dir, device);
    ModelSpec ps{"predictor run " + predictor_dir, p->info().camera_names, p->info().image_height,
                 p->info().image_width, true};
    for (int k = 0; k < 4; ++k) {
      ps.action_low[k] = p->info().action_low[k];
      ps.action_high[k] = p->info().action_high[k];
    }
    CheckModelMatchesRobot(ps, robot);
    m.predictor = std::move(p);
  }
  if (!registration_dir.empty()) {
    auto r = registration::LearnedRegistration::Load(registration_dir, device);
    CheckModelMatchesRobot({"registration run " + registration_dir, r->info().camera_names, r->info().image_height,
                            r->info().image_width, false},
                           robot);
    m.registration = std::move(r);
  }
  return m;
}

EpisodeResult RunTaskEpisode(robot::Robot& robot, const Models& models, const std::string& cost,
                             const task::Task& task, const RunnerOptions& o, const std::string& out_dir) {
  CheckCostName(cost);
  VMPC_CHECK(models.predictor != nullptr, "deploy: no predictor loaded (--predictor)");
  task::CheckTaskMatchesRobot(task, robot.camera_names(), robot.image_height(), robot.image_width(), "the task");
  EpisodeRun run;
  run.robot = &robot;
  run.predictor = models.predictor.get();
  run.task = &task;
  run.out_dir = out_dir;
  if (robot.privileged() != nullptr && task.sim.present) {
    run.first = task::ResetToTask(robot, task);
    run.truth = SimObjectTruth(robot, task.sim.object);
    robot::SimPrivileged* sim = robot.privileged();
    const int object = task.sim.object;
    run.truth_position = [sim, object] { return sim->ObjectPoses()[object].position; };
    run.goal_position = task.sim.goal_pose.position;
  } else {
    run.first = robot.Observe();
  }
  std::unique_ptr<PointEstimator> est;
  if (cost == "registration") {
    VMPC_CHECK(models.registration != nullptr, "--cost registration needs a registration model: pass --registration "
                                               "runs/NAME (train one with `vmpc train-registration`)");
    est = MakeRegistrationEstimator(*models.registration, o.registration);
  } else if (cost == "propagation") {
    est = MakePropagationEstimator(*models.predictor, DeriveSeed(o.episode.seed, {0x9e0}));
  } else if (cost == "tracker") {
    est = MakeTrackerEstimator(o.tracker);
  } else if (cost == "do-nothing") {
    VMPC_CHECK(run.truth != nullptr, "--cost do-nothing is the simulated benchmark's baseline (zero actions, scored "
                                     "by the simulator); it needs a simulated task on --robot sim");
    est = MakeOracleEstimator(run.truth);  // only for the logged estimates; nothing is planned
  } else {
    VMPC_CHECK(run.truth != nullptr, "--cost oracle needs the simulation's true object positions (a simulated task "
                                     "on --robot sim); use registration, propagation or tracker on a real robot");
    est = MakeOracleEstimator(run.truth);
  }
  run.estimator = est.get();
  EpisodeOptions episode = o.episode;
  episode.do_nothing = cost == "do-nothing";
  return RunEpisode(run, episode);
}

}  // namespace vmpc::deploy
