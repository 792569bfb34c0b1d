#pragma once
/// What `vmpc deploy` and `vmpc benchmark` share: loading the two run folders
/// and checking them against the robot, choosing the cost by name, and
/// running one task's episode into a folder.
///
///   Models m = LoadModels("runs/pred", "runs/reg", c10::kCPU, *robot);
///   EpisodeResult r = RunTaskEpisode(*robot, m, Cost::kRegistration, task, options, "out/ep0");
#include <c10/core/Device.h>

#include <memory>
#include <string>
#include <vector>

#include "vmpc/deploy/episode.h"
#include "vmpc/deploy/estimators.h"

namespace vmpc::deploy {

/// The costs of docs/design.md section 6.  do-nothing (zero actions, sim
/// only) is the baseline row every simulated benchmark table shows, which
/// must be at 0 %.
enum class Cost { kRegistration, kPropagation, kTracker, kOracle, kDoNothing };

/// One row per cost: its name and what it needs.  Its estimator is made in
/// one place (RunTaskEpisode's switch).
struct CostInfo {
  Cost cost;
  const char* name;         ///< as flags, configs, folders and episodes.csv write it
  bool needs_registration;  ///< a registration run folder (--registration)
  bool needs_truth;         ///< the simulator's true object positions: simulation only
  bool needs_tracker;       ///< the tracker's options, checked against the images
  bool plans;               ///< false: zero actions, nothing planned (the baseline)
};

/// Every cost, in the order tables list them.
const std::vector<CostInfo>& Costs();
const CostInfo& InfoOf(Cost cost);
/// The costs' names in the order of Costs(): registration, propagation, tracker, oracle, do-nothing.
const std::vector<std::string>& CostNames();
/// @throws vmpc::Error listing the valid names.
Cost ParseCost(const std::string& name);
/// Each name parsed, in their order.  @throws vmpc::Error as ParseCost.
std::vector<Cost> ParseCosts(const std::vector<std::string>& names);

struct Models {
  std::shared_ptr<predictor::Predictor> predictor;
  std::shared_ptr<registration::Registration> registration;  ///< null when not loaded
};

/// What a run folder was trained with, for the checks below.
struct ModelSpec {
  std::string what;  ///< "predictor run runs/P"
  std::vector<std::string> cameras;
  int image_height = 0, image_width = 0;
  bool has_actions = false;
  std::array<double, 4> action_low{}, action_high{};
};
/// @throws vmpc::Error naming the mismatch (cameras, image size or action
/// space) between the model and the robot.
void CheckModelMatchesRobot(const ModelSpec& model, const robot::Robot& robot);

/// The predictor run folders of `--predictor A,B,...` (one folder: itself).
/// @throws vmpc::Error on an empty entry.
std::vector<std::string> PredictorRunDirs(const std::string& list);

/// Loads `predictor_dir` and `registration_dir`, each unless empty (a caller
/// that brings its own predictor, e.g. the simulator, passes none); both
/// checked against the robot.  `predictor_dir` may list several run folders,
/// comma-separated: their ensemble is the predictor (predictor::EnsemblePredictor).
/// @throws vmpc::Error naming the folder and the mismatch.
Models LoadModels(const std::string& predictor_dir, const std::string& registration_dir, c10::Device device,
                  const robot::Robot& robot);

struct RunnerOptions {
  EpisodeOptions episode;
  TrackerOptions tracker;
  RegistrationEstimatorOptions registration;
  /// Where the learned models run: cpu, cuda, cuda:N (the app parses it).
  std::string device = "cpu";
  /// `--predictor sim`: the simulator-as-the-model's threads (deploy::SimPredictorOptions).
  int sim_predictor_workers = 1;
};

/// The config's keys, once (vmpc/config/fields.h).
template <class V>
void VisitFields(V& v, RunnerOptions& o) {
  VisitFields(v, o.episode);
  VisitFields(v, o.tracker);
  VisitFields(v, o.registration);
  v("deploy.device", o.device);
  v("sim_predictor.workers", o.sim_predictor_workers);
}

/// The task fits the robot (cameras, image size) and, on a simulated robot,
/// carries the scene it was made in ([sim]), which the robot rebuilds with
/// the task's object where the task says (the robot is reset to it): in
/// simulation success is judged only from the true object position.
/// @throws vmpc::Error naming `source`.
void CheckTaskForRobot(const task::Task& task, robot::Robot& robot, const std::string& source);

/// Puts the robot into the task's start (simulation: its scene; a real
/// robot: the current view), makes the cost's estimator, runs the episode
/// into `out_dir`.  @throws vmpc::Error on a cost the models or the robot
/// cannot serve (registration without a registration model, oracle on a
/// real robot) or a task that does not fit the robot.
EpisodeResult RunTaskEpisode(robot::Robot& robot, const Models& models, Cost cost,
                             const task::Task& task, const RunnerOptions& options, const std::string& out_dir);

}  // namespace vmpc::deploy
