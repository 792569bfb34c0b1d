#include "vmpc/deploy/episode_recorder.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vmpc/core/fs.h"
#include "vmpc/core/text.h"
#include "vmpc/flow/warp.h"

namespace vmpc::deploy {
namespace {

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

// goal-registered estimates blue, start-registered (and direct) ones red
std::array<std::uint8_t, 3> RoleColour(const Estimates& e, size_t k) {
  return k < e.roles.size() && e.roles[k] == EstimateRole::kGoal ? kBlue : kRed;
}

std::string Numbered(const char* pattern, int t) {
  char name[64];
  std::snprintf(name, sizeof(name), pattern, t);
  return name;
}

}  // namespace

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

EpisodeRecorder::EpisodeRecorder(std::string out_dir, const task::Task& task, const EpisodeOptions& options,
                                 bool with_truth)
    : out_(std::move(out_dir)), task_(task), o_(options), with_truth_(with_truth) {
  MakeDirs(out_);
  if (o_.write_frames) {
    MakeDirs(out_ + "/frames");
    MakeDirs(out_ + "/plans");
  }
}

void EpisodeRecorder::Begin(const robot::Observation& first, const Estimates& first_estimates) {
  for (size_t v = 0; v < task_.cameras.size(); ++v)
    viz::WritePng(out_ + "/i0_" + task_.cameras[v].name + ".png", first.cameras[v].image);
  task::WriteTask(out_ + "/task.toml", task_);
  csv_ << "step,dx,dy,dz,dyaw,replanned,best_cost,expected_px,promised_next_px,promised_end_px,plan_s,estimate_s,"
          "predict_s,cost_s,est_dist_px";
  for (const auto& camera : task_.cameras)
    for (const std::string& label : first_estimates.labels) {
      const std::string p = camera.name + "_" + label;
      csv_ << "," << p << "_x," << p << "_y," << p << "_lambda";
    }
  if (with_truth_) csv_ << ",true_px";
  csv_ << "\n";
}

viz::Image EpisodeRecorder::Picture(const robot::Observation& obs, const Estimates& e) const {
  const int s = o_.picture_scale;
  std::vector<viz::Image> row;
  for (size_t v = 0; v < task_.cameras.size(); ++v) {
    viz::Image im = Upscale(obs.cameras[v].image, s);
    for (const Point& g : task_.cameras[v].goal_points) Mark(im, g, s, kGreen);
    for (size_t k = 0; k < e.points[v].size(); ++k) Mark(im, e.points[v][k], s, RoleColour(e, k));
    row.push_back(std::move(im));
  }
  viz::TileOptions to;
  to.pad = 2;
  return viz::Tile({row}, to);
}

void EpisodeRecorder::Preview(int t, const robot::Observation& obs, const predictor::PredictorOutput& rollout,
                              const Estimates& e, int repeat) {
  if (!WantsPreview()) return;
  const int T = static_cast<int>(rollout.frames.size(0));
  std::vector<std::vector<viz::Image>> rows;
  for (size_t v = 0; v < task_.cameras.size(); ++v) {
    std::vector<viz::Image> row{Upscale(obs.cameras[v].image, 2)};
    for (int tau = repeat - 1; tau < T; tau += repeat) {
      viz::Image im = Upscale(ToImage(rollout.frames[tau][v]), 2);
      if (rollout.distributions.defined()) {
        const at::Tensor m = flow::ExpectedPosition(rollout.distributions[tau][v]);  // [K, 2]
        for (int64_t k = 0; k < m.size(0); ++k)
          Mark(im, {m[k][0].item<double>(), m[k][1].item<double>()}, 2, RoleColour(e, static_cast<size_t>(k)));
      }
      for (const Point& g : task_.cameras[v].goal_points) Mark(im, g, 2, kGreen);
      row.push_back(std::move(im));
    }
    rows.push_back(std::move(row));
  }
  viz::WritePng(out_ + Numbered("/plans/%03d.png", t), viz::Tile(rows));
  ++previews_;
}

void EpisodeRecorder::Step(int t, const robot::Observation& obs, const Estimates& e, const robot::Action& action,
                           const StepTiming& timing, std::optional<double> true_px) {
  if (o_.write_frames) {
    viz::Image pic = Picture(obs, e);
    viz::WritePng(out_ + Numbered("/frames/%03d.png", t), pic);
    video_.push_back(std::move(pic));
  }
  csv_ << t << "," << Fixed(action[0], 5) << "," << Fixed(action[1], 5) << "," << Fixed(action[2], 5) << ","
       << Fixed(action[3], 5) << "," << (timing.replanned ? 1 : 0) << ","
       << (timing.replanned ? Fixed(timing.best_cost) : "") << ","
       << (timing.replanned ? Fixed(timing.expected_px) : "") << ","
       << (timing.replanned ? Fixed(timing.promised_next_px) : "") << ","
       << (timing.replanned ? Fixed(timing.promised_end_px) : "") << "," << Fixed(timing.plan_s, 4) << ","
       << Fixed(timing.estimate_s, 4) << "," << Fixed(timing.predict_s, 4) << "," << Fixed(timing.cost_s, 4) << ","
       << Fixed(EstimatedDistance(e, 0));
  const auto w = e.weights.to(torch::kFloat64).contiguous();
  for (size_t v = 0; v < e.points.size(); ++v)
    for (size_t k = 0; k < e.points[v].size(); ++k)
      csv_ << "," << Fixed(e.points[v][k][0]) << "," << Fixed(e.points[v][k][1]) << ","
           << Fixed(w[static_cast<int64_t>(v)][static_cast<int64_t>(k)].item<double>(), 4);
  if (with_truth_) csv_ << "," << (true_px ? Fixed(*true_px) : "");
  csv_ << "\n";
}

void EpisodeRecorder::Plan(const Eigen::MatrixXd& plan) {
  std::ostringstream pc;
  pc << "step,dx,dy,dz,dyaw\n";
  for (Eigen::Index i = 0; i < plan.rows(); ++i)
    pc << i << "," << Fixed(plan(i, 0), 5) << "," << Fixed(plan(i, 1), 5) << "," << Fixed(plan(i, 2), 5) << ","
       << Fixed(plan(i, 3), 5) << "\n";
  WriteTextFile(out_ + "/plan.csv", pc.str());
}

void EpisodeRecorder::Finish(const robot::Observation& obs, const Estimates& last, const EpisodeResult& result) {
  if (o_.write_frames) {
    viz::Image pic = Picture(obs, last);
    viz::WritePng(out_ + "/frames/final.png", pic);
    video_.push_back(pic);
    viz::WriteVideo(out_ + "/episode.mp4", video_, 5.0, 1);
    // the episode at a glance: 9 evenly spaced frames (the last included), 3 per row
    std::vector<std::vector<viz::Image>> rows;
    const size_t n = video_.size(), picks = std::min<size_t>(n, 9);
    for (size_t i = 0; i < picks; ++i) {
      if (i % 3 == 0) rows.emplace_back();
      rows.back().push_back(video_[picks == 1 ? 0 : i * (n - 1) / (picks - 1)]);
    }
    viz::TileOptions grid;
    grid.pad = 6;
    viz::WritePng(out_ + "/strip.png", viz::Tile(rows, grid));
  }
  WriteTextFile(out_ + "/steps.csv", csv_.str());
  WriteTextFile(out_ + "/result.json", result.ToJson());
}

}  // namespace vmpc::deploy
