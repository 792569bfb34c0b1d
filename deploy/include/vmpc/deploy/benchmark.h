#pragma once
/// The pushing benchmark (docs/design.md section 9): seeded simulated tasks of each
/// task set, every task run with every cost, resumable, in parallel workers.
/// Each task's seed depends only on (benchmark seed, set, index), and each
/// episode's planner seed only on the task and the draw, so results do not
/// depend on the worker count or on which episodes were resumed.  With
/// benchmark.planner_draws = D every (task, cost) is run D times with D planner
/// seeds (draw 0 is the seed of a one-draw benchmark): a success *rate* per
/// task rather than one Bernoulli draw.
///
///   out/episodes/<set>_<NN>/<cost>/   the `vmpc deploy` folder of one episode (+ row.csv); draw d >= 1: <cost>_draw<d>/
///   out/episodes.csv                  one row per episode
///   out/summary.md                    success rate per cost and task set (the paper's table)
///
///   BenchmarkReport r = RunBenchmark(options);
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vmpc/deploy/runner.h"

namespace vmpc::deploy {

struct EpisodeRow {
  std::string task_set;
  int task = 0;
  std::uint64_t task_seed = 0;
  std::string cost;
  double start_px = 0;  ///< first camera, true, px at 48×64
  double start_cm = 0;
  double final_px = 0;
  double final_cm = 0;
  bool success = false;
  int steps = 0;
  double plan_s = 0;  ///< mean per replan
  std::string end;
  int draw = 0;  ///< the planner draw (benchmark.planner_draws); files without the column: 0
};

struct BenchmarkOptions {
  std::vector<std::string> task_sets = {"long", "short"};
  int tasks_per_set = 25;  ///< 50 tasks in all, as the paper's simulation
  std::uint64_t seed = 0;
  std::vector<std::string> costs = CostNames();
  int workers = 1;
  int planner_draws = 1;  ///< episodes per (task, cost), each with its own planner seed
  RunnerOptions runner;
  std::string out_dir;
  /// Called once per worker thread (a simulated robot owns a GL context).
  std::function<std::unique_ptr<robot::Robot>()> make_robot;
  std::function<Models(robot::Robot&)> load_models;
  std::atomic<bool>* stop = nullptr;
};

/// The [benchmark] keys, once (vmpc/config/fields.h); the runner's are its
/// own (RunnerOptions), read and checked with the deploy config.
template <class V>
void VisitFields(V& v, BenchmarkOptions& o) {
  v("benchmark.task_sets", o.task_sets);
  v("benchmark.tasks_per_set", o.tasks_per_set);
  v("benchmark.seed", o.seed);
  v("benchmark.costs", o.costs);
  v("benchmark.workers", o.workers);
  v("benchmark.planner_draws", o.planner_draws);
}

struct BenchmarkReport {
  std::vector<EpisodeRow> rows;  ///< every finished episode, in (set, task, draw, cost) order
  int ran = 0, reused = 0;
  bool interrupted = false;
};

/// The seed of task `index` of `task_set`.
std::uint64_t BenchmarkTaskSeed(std::uint64_t seed, const std::string& task_set, int index);
/// The planner's seed (deploy.seed) for draw `draw` of the task with `task_seed`.
std::uint64_t BenchmarkPlannerSeed(std::uint64_t task_seed, int draw);

/// @throws vmpc::Error on bad options (unknown set or cost, no tasks).
BenchmarkReport RunBenchmark(const BenchmarkOptions& options);

/// The operator of a real-robot benchmark: answers when the start scene is
/// set up, and marks points on a frame (clicks, or typed "cam:x,y").
struct BenchmarkOperator {
  /// Returns once the operator has set up the start scene (the prompt is printed before).
  /// @throws vmpc::Error when no answer can come (end of input).
  std::function<void()> wait_for_scene;
  /// One point per camera on `frame`, where `what` is (the object to move, where it ended).
  std::function<std::vector<task::Point>(const robot::Observation& frame, const std::string& what)> mark;
};

/// Every cost can run without the simulator's truth.  @throws vmpc::Error
/// naming the first that cannot (oracle, do-nothing).
void CheckCostsForRealRobot(const std::vector<std::string>& costs);

/// The real-robot benchmark: every task file with every cost of `options`;
/// the operator sets up each start scene, marks the start point(s) where the
/// task has none and where the object ended on the final frame.  Resumable
/// per episode, the same episodes.csv / summary.md as in simulation (task set
/// "real", no cm).  `options.make_robot`/`load_models` are not used.
/// @throws vmpc::Error on a task that does not fit the robot, or a cost that needs the simulator.
BenchmarkReport RunRealBenchmark(const BenchmarkOptions& options, const std::vector<std::string>& task_files,
                                 robot::Robot& robot, const Models& models, const BenchmarkOperator& op);

/// episodes.csv, written atomically; and back.  @throws vmpc::Error naming
/// the file, line and column on a malformed file.
void WriteEpisodesCsv(const std::string& path, const std::vector<EpisodeRow>& rows);
std::vector<EpisodeRow> ReadEpisodesCsv(const std::string& path);

/// The paper's table: success rate per cost (rows) and task set (columns),
/// with the number of tasks, and the mean final distance in cm.
std::string SummaryMarkdown(const std::vector<EpisodeRow>& rows, double success_px);

}  // namespace vmpc::deploy
