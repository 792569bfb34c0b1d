#include "vmpc/deploy/runner.h"

#include <cmath>

#include "vmpc/core/error.h"
#include "vmpc/core/random.h"
#include "vmpc/predictor/ensemble_predictor.h"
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

const std::vector<CostInfo>& Costs() {
  //                                 cost                  name            registration truth  tracker plans
  static const std::vector<CostInfo> costs = {{Cost::kRegistration, "registration", true, false, false, true},
                                              {Cost::kPropagation, "propagation", false, false, false, true},
                                              {Cost::kTracker, "tracker", false, false, true, true},
                                              {Cost::kOracle, "oracle", false, true, false, true},
                                              {Cost::kDoNothing, "do-nothing", false, true, false, false}};
  return costs;
}

const CostInfo& InfoOf(Cost cost) {
  for (const auto& c : Costs())
    if (c.cost == cost) return c;
  Fail("internal: a cost without its row in Costs()");
}

const std::vector<std::string>& CostNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& c : Costs()) n.push_back(c.name);
    return n;
  }();
  return names;
}

Cost ParseCost(const std::string& name) {
  for (const auto& c : Costs())
    if (name == c.name) return c.cost;
  Fail("--cost '", name, "' is not a cost; valid costs are: ", Join(CostNames()));
}

std::vector<Cost> ParseCosts(const std::vector<std::string>& names) {
  std::vector<Cost> costs;
  for (const auto& n : names) costs.push_back(ParseCost(n));
  return costs;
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

namespace {

// What CheckTaskForRobot checks but the scene
void CheckTaskFits(const task::Task& task, robot::Robot& robot, const std::string& source) {
  task::CheckTaskMatchesRobot(task, robot.camera_names(), robot.image_height(), robot.image_width(), source);
  VMPC_CHECK(robot.privileged() == nullptr || task.sim.present, source,
             " has no [sim] table (the scene it was made in): a simulated robot could neither rebuild the scene nor "
             "judge success from the true object position; make the task with `vmpc make-task --robot sim`, or use "
             "--task-seed");
}

// The simulated robot in the task's start scene; a scene that differs names `source`
robot::Observation ResetTo(const task::Task& task, robot::Robot& robot, const std::string& source) {
  try {
    return task::ResetToTask(robot, task);
  } catch (const Error& e) {
    Fail(source, ": ", e.what());
  }
}

}  // namespace

void CheckTaskForRobot(const task::Task& task, robot::Robot& robot, const std::string& source) {
  CheckTaskFits(task, robot, source);
  if (robot.privileged() != nullptr) ResetTo(task, robot, source);
}

std::vector<std::string> PredictorRunDirs(const std::string& list) {
  std::vector<std::string> dirs;
  std::string::size_type start = 0;
  while (true) {
    const auto comma = list.find(',', start);
    dirs.push_back(list.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    VMPC_CHECK(!dirs.back().empty(), "--predictor '", list, "': an empty run folder in the list; give one folder, or "
               "several separated by commas (an ensemble)");
    if (comma == std::string::npos) return dirs;
    start = comma + 1;
  }
}

Models LoadModels(const std::string& predictor_dir, const std::string& registration_dir, c10::Device device,
                  const robot::Robot& robot) {
  Models m;
  if (!predictor_dir.empty()) {
    std::vector<std::shared_ptr<predictor::Predictor>> members;
    const std::vector<std::string> dirs = PredictorRunDirs(predictor_dir);
    for (const std::string& dir : dirs) {
      auto p = predictor::LearnedPredictor::Load(dir, device);
      ModelSpec ps{"predictor run " + dir, p->info().camera_names, p->info().image_height, p->info().image_width,
                   true};
      for (int k = 0; k < 4; ++k) {
        ps.action_low[k] = p->info().action_low[k];
        ps.action_high[k] = p->info().action_high[k];
      }
      CheckModelMatchesRobot(ps, robot);
      members.push_back(std::move(p));
    }
    if (members.size() == 1)
      m.predictor = std::move(members.front());
    else
      m.predictor = std::make_shared<predictor::EnsemblePredictor>(std::move(members), dirs);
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

EpisodeResult RunTaskEpisode(robot::Robot& robot, const Models& models, Cost cost, const task::Task& task,
                             const RunnerOptions& o, const std::string& out_dir) {
  const CostInfo& info = InfoOf(cost);
  VMPC_CHECK(models.predictor != nullptr, "deploy: no predictor loaded (--predictor)");
  CheckTaskFits(task, robot, "the task");
  EpisodeRun run;
  run.robot = &robot;
  run.predictor = models.predictor.get();
  run.task = &task;
  run.out_dir = out_dir;
  if (robot.privileged() != nullptr) {
    run.first = ResetTo(task, robot, "the task");
    run.truth = SimObjectTruth(robot, task.sim.object);
    robot::SimPrivileged* sim = robot.privileged();
    const int object = task.sim.object;
    run.truth_position = [sim, object] { return sim->ObjectPoses()[object].position; };
    run.goal_position = task.sim.goal_pose.position;
  } else {
    run.first = robot.Observe();
  }
  VMPC_CHECK(!info.needs_registration || models.registration != nullptr, "--cost ", info.name, " needs a registration "
             "model: pass --registration runs/NAME (train one with `vmpc train-registration`)");
  if (info.needs_truth && run.truth == nullptr) {
    if (cost == Cost::kDoNothing)
      Fail("--cost do-nothing is the simulated benchmark's baseline (zero actions, scored by the simulator); it needs "
           "a simulated task on --robot sim");
    Fail("--cost ", info.name, " needs the simulation's true object positions (a simulated task on --robot sim); use "
         "registration, propagation or tracker on a real robot");
  }
  std::unique_ptr<PointEstimator> est;
  switch (cost) {
    case Cost::kRegistration: est = MakeRegistrationEstimator(*models.registration, o.registration); break;
    case Cost::kPropagation:
      est = MakePropagationEstimator(*models.predictor, DeriveSeed(o.episode.seed, {0x9e0}));
      break;
    case Cost::kTracker: est = MakeTrackerEstimator(o.tracker); break;
    case Cost::kOracle: est = MakeOracleEstimator(run.truth); break;
    case Cost::kDoNothing: est = MakeOracleEstimator(run.truth); break;  // only for the logged estimates
  }
  run.estimator = est.get();
  EpisodeOptions episode = o.episode;
  episode.do_nothing = !info.plans;
  return RunEpisode(run, episode);
}

}  // namespace vmpc::deploy
