#pragma once
/// What one episode leaves in its folder (the list is in episode.h): the
/// control loop (RunEpisode) says what happened, the recorder writes it —
/// steps.csv, the annotated frames, the video and the strip, the plan
/// previews, the dry run's plan and result.json.
///
///   EpisodeRecorder rec(out_dir, task, options, /*with_truth=*/true);
///   rec.Begin(first, first_estimates);
///   ... rec.Preview(t, obs, rollout, estimates, repeat); rec.Step(t, obs, estimates, action, timing, true_px);
///   rec.Finish(final_obs, final_estimates, result);
#include <Eigen/Core>

#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "vmpc/deploy/episode.h"
#include "vmpc/viz/image.h"

namespace vmpc::deploy {

/// One real step's planning figures, for steps.csv.
struct StepTiming {
  bool replanned = false;
  double best_cost = 0;  ///< of the replan (written only when replanned)
  /// What the replan's plan promises (PredictorCost::PlanDistances, written only
  /// when replanned): the expected distance now, after one step, at the horizon.
  double expected_px = 0, promised_next_px = 0, promised_end_px = 0;
  double plan_s = 0, estimate_s = 0, predict_s = 0, cost_s = 0;
};

/// The λ-weighted distance of camera v's estimates to their goals, px.
double EstimatedDistance(const Estimates& e, int v);

class EpisodeRecorder {
 public:
  /// Creates `out_dir` (and frames/, plans/ when the options write frames).
  EpisodeRecorder(std::string out_dir, const task::Task& task, const EpisodeOptions& options, bool with_truth);

  /// I_0 per camera, the task file and the steps.csv header (one column
  /// triple per camera and estimate).
  void Begin(const robot::Observation& first, const Estimates& first_estimates);
  /// Whether the next replan's preview is written (frames on, previews left).
  bool WantsPreview() const { return o_.write_frames && previews_ < o_.plan_previews; }
  /// The best plan's predicted frames at replan `t` (every `repeat`-th
  /// step, with the expected positions), for the first plan_previews replans.
  void Preview(int t, const robot::Observation& obs, const predictor::PredictorOutput& rollout,
               const Estimates& estimates, int repeat);
  /// One executed step: the annotated frame and a steps.csv row.
  void Step(int t, const robot::Observation& obs, const Estimates& estimates, const robot::Action& action,
            const StepTiming& timing, std::optional<double> true_px);
  /// The dry run's plan, plan.csv.
  void Plan(const Eigen::MatrixXd& plan);
  /// The final frame, episode.mp4, strip.png, steps.csv and result.json.
  void Finish(const robot::Observation& obs, const Estimates& last, const EpisodeResult& result);

 private:
  viz::Image Picture(const robot::Observation& obs, const Estimates& e) const;

  std::string out_;
  const task::Task& task_;
  const EpisodeOptions& o_;
  bool with_truth_;
  std::ostringstream csv_;
  std::vector<viz::Image> video_;
  int previews_ = 0;
};

}  // namespace vmpc::deploy
