#include "vmpc/deploy/estimators.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "vmpc/core/error.h"
#include "vmpc/flow/patch.h"
#include "vmpc/flow/warp.h"

namespace vmpc::deploy {
namespace {

/// Builds the non-distribution parts shared by estimators with one estimate per point.
Estimates FromPoints(const std::vector<std::vector<Point>>& points, const task::Task& task, int H, int W) {
  const int V = static_cast<int>(points.size()), K = static_cast<int>(points[0].size());
  Estimates e;
  e.points = points;
  auto pts = torch::empty({V, K, 2});
  auto goals = torch::empty({V, K, 2});
  for (int v = 0; v < V; ++v)
    for (int k = 0; k < K; ++k) {
      pts[v][k][0] = points[v][k][0];
      pts[v][k][1] = points[v][k][1];
      goals[v][k][0] = task.cameras[v].goal_points[k][0];
      goals[v][k][1] = task.cameras[v].goal_points[k][1];
    }
  e.distributions = flow::SplatPoints(pts, H, W);
  e.goals = goals;
  e.weights = torch::full({V, K}, 1.0 / (V * K));
  for (int k = 0; k < K; ++k) {
    e.labels.push_back("est" + std::to_string(k));
    e.roles.push_back(EstimateRole::kDirect);
  }
  return e;
}

void CheckStart(const task::Task& task, const robot::Observation& first, const std::string& who) {
  VMPC_CHECK(task.has_start(), who, ": the task has no start_points (d_0); give them in the task file or with "
                                    "--point x,y on the first frame");
  VMPC_CHECK(first.cameras.size() == task.cameras.size(), who, ": the robot has ", first.cameras.size(),
             " cameras but the task ", task.cameras.size());
}

// --- registration ----------------------------------------------------------

class RegistrationEstimator : public PointEstimator {
 public:
  RegistrationEstimator(registration::Registration& r, RegistrationEstimatorOptions o) : r_(r), o_(o) {}

  void Begin(const robot::Observation& first, const task::Task& task) override {
    CheckStart(task, first, "registration");
    task_ = task;
    const int V = static_cast<int>(task.cameras.size());
    std::vector<at::Tensor> targets;
    const at::Tensor i0 = ObservationTensor(first);
    for (int v = 0; v < V; ++v) targets.push_back(i0[v]);
    for (int v = 0; v < V; ++v) targets.push_back(ImageTensor(task.cameras[v].goal_image));
    targets_ = torch::stack(targets);
    H_ = static_cast<int>(i0.size(2));
    W_ = static_cast<int>(i0.size(3));
  }

  Estimates Estimate(const robot::Observation& now) override {
    const int V = static_cast<int>(task_.cameras.size()), N = task_.num_points(), K = 2 * N;
    const at::Tensor it = ObservationTensor(now);
    const at::Tensor sources = torch::cat({it, it});
    const at::Tensor flows = r_.Register(sources, targets_).to(torch::kCPU, torch::kFloat32);
    const at::Tensor warped = flow::Warp(sources, flows);
    const int patch = o_.patch > 0 ? o_.patch : flow::PatchSize(H_);
    Estimates e;
    e.points.assign(V, std::vector<Point>(K));
    e.errors.assign(V, std::vector<double>(K));
    auto goals = torch::empty({V, K, 2});
    std::vector<double> all_errors;
    for (int v = 0; v < V; ++v)
      for (int k = 0; k < K; ++k) {
        const bool start = k < N;
        const int i = k % N, j = start ? v : V + v;  // pair index: starts, then goals
        const Point d = start ? task_.cameras[v].start_points[i] : task_.cameras[v].goal_points[i];
        const Point m = flow::PatchMedian(flows[j], d, patch);
        e.points[v][k] = {d[0] + m[0], d[1] + m[1]};
        e.errors[v][k] = flow::PatchError(targets_[j], warped[j], d, patch);
        all_errors.push_back(e.errors[v][k]);
        goals[v][k][0] = task_.cameras[v].goal_points[i][0];
        goals[v][k][1] = task_.cameras[v].goal_points[i][1];
      }
    const std::vector<double> lambda = LambdaWeights(all_errors, o_.epsilon);
    e.weights = torch::from_blob(const_cast<double*>(lambda.data()), {V, K}, torch::kFloat64).to(torch::kFloat32);
    auto pts = torch::empty({V, K, 2});
    for (int v = 0; v < V; ++v)
      for (int k = 0; k < K; ++k) {
        pts[v][k][0] = e.points[v][k][0];
        pts[v][k][1] = e.points[v][k][1];
      }
    e.distributions = flow::SplatPoints(pts, H_, W_);
    e.goals = goals;
    for (int k = 0; k < K; ++k) {
      e.labels.push_back((k < N ? "start" : "goal") + std::to_string(k % N));
      e.roles.push_back(k < N ? EstimateRole::kStart : EstimateRole::kGoal);
    }
    return e;
  }

  std::string name() const override { return "registration"; }

 private:
  registration::Registration& r_;
  RegistrationEstimatorOptions o_;
  task::Task task_;
  at::Tensor targets_;
  int H_ = 0, W_ = 0;
};

// --- propagation -----------------------------------------------------------

class PropagationEstimator : public PointEstimator {
 public:
  PropagationEstimator(predictor::Predictor& p, std::uint64_t seed) : p_(p), seed_(seed) {}

  void Begin(const robot::Observation& first, const task::Task& task) override {
    CheckStart(task, first, "propagation");
    task_ = task;
    const at::Tensor i0 = ObservationTensor(first);
    H_ = static_cast<int>(i0.size(2));
    W_ = static_cast<int>(i0.size(3));
    std::vector<std::vector<Point>> d0;
    for (const auto& c : task.cameras) d0.push_back(c.start_points);
    current_ = FromPoints(d0, task, H_, W_);
    prev_ = now_ = i0;
    state_ = first.state;
    step_ = 0;
  }

  Estimates Estimate(const robot::Observation&) override { return current_; }

  void Executed(const robot::Action& a, const robot::Observation& next) override {
    predictor::PredictorInput in;
    in.context = torch::stack({prev_, now_}).unsqueeze(0);
    in.state = torch::tensor(std::vector<float>(state_.begin(), state_.end())).unsqueeze(0);
    in.actions = torch::tensor(std::vector<float>(a.begin(), a.end())).view({1, 1, 4});
    in.distributions = current_.distributions.unsqueeze(0);
    in.seed = seed_ + static_cast<std::uint64_t>(step_++);
    const predictor::PredictorOutput out = p_.Predict(in);
    current_.distributions = flow::Renormalize(out.distributions[0][0].to(torch::kCPU, torch::kFloat32));
    // the expected positions, for logs and pictures
    const at::Tensor mean = flow::ExpectedPosition(current_.distributions);  // [V, K, 2]
    auto acc = mean.accessor<float, 3>();
    for (size_t v = 0; v < current_.points.size(); ++v)
      for (size_t k = 0; k < current_.points[v].size(); ++k) current_.points[v][k] = {acc[v][k][0], acc[v][k][1]};
    prev_ = now_;
    now_ = ObservationTensor(next);
    state_ = next.state;
  }

  std::string name() const override { return "propagation"; }

 private:
  predictor::Predictor& p_;
  std::uint64_t seed_;
  task::Task task_;
  Estimates current_;
  at::Tensor prev_, now_;
  robot::State state_{};
  int H_ = 0, W_ = 0, step_ = 0;
};

// --- OpenCV MIL tracker ----------------------------------------------------

cv::Mat ToBgr(const viz::Image& im, int upscale) {
  cv::Mat rgb(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.rgb.data()));
  cv::Mat bgr, big;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  if (upscale <= 1) return bgr;
  cv::resize(bgr, big, cv::Size(), upscale, upscale, cv::INTER_LINEAR);
  return big;
}

}  // namespace

void CheckTrackerOptions(const TrackerOptions& o, int height, int width) {
  const int smaller = std::min(height, width);
  VMPC_CHECK(o.box >= 3 && 2 * o.box <= smaller, "tracker.box must be 3 px to half the image's smaller side (",
             smaller / 2, " px: the tracker samples patches around the box), got ", o.box);
  VMPC_CHECK(o.upscale >= 1 && o.upscale <= 16, "tracker.upscale must be 1 to 16, got ", o.upscale);
}

namespace {

class TrackerEstimator : public PointEstimator {
 public:
  explicit TrackerEstimator(TrackerOptions o) : o_(o) {}

  void Begin(const robot::Observation& first, const task::Task& task) override {
    CheckStart(task, first, "tracker");
    CheckTrackerOptions(o_, first.cameras.at(0).image.height, first.cameras.at(0).image.width);
    task_ = task;
    // MIL samples patches with OpenCV's (per-thread) RNG: one thread and a
    // fixed seed, so the same episode tracks the same way
    cv::setNumThreads(1);
    cv::theRNG().state = 0x5eed;
    trackers_.clear();
    boxes_.clear();
    init_.clear();
    points_.clear();
    for (size_t v = 0; v < task.cameras.size(); ++v) {
      const auto& cam = first.cameras[v];
      const viz::Image& native = cam.native.rgb.empty() ? cam.image : cam.native;
      scale_ = static_cast<double>(native.width) * o_.upscale / cam.image.width;
      const cv::Mat frame = ToBgr(native, o_.upscale);
      points_.push_back(task.cameras[v].start_points);
      trackers_.emplace_back();
      boxes_.emplace_back();
      init_.emplace_back();
      for (const Point& p : task.cameras[v].start_points) {
        // native pixel centres: stored pixel i covers native [s i, s i + s)
        const int side = static_cast<int>(std::lround(o_.box * scale_));
        cv::Rect box(static_cast<int>(std::lround(ToNative(p[0]) - (side - 1) / 2.0)),
                     static_cast<int>(std::lround(ToNative(p[1]) - (side - 1) / 2.0)), side, side);
        box &= cv::Rect(0, 0, frame.cols, frame.rows);
        auto t = cv::TrackerMIL::create();
        try {
          t->init(frame, box);
        } catch (const cv::Exception& e) {
          Fail("tracker: OpenCV's MIL tracker refused the ", box.width, "x", box.height, " px box at (", box.x, ", ",
               box.y, ") of a ", frame.cols, "x", frame.rows, " frame (", e.what(), "); choose another tracker.box");
        }
        trackers_.back().push_back(t);
        boxes_.back().push_back(box);
        init_.back().push_back(box);
      }
    }
    first_ = true;
  }

  Estimates Estimate(const robot::Observation& now) override {
    if (!first_) {
      for (size_t v = 0; v < trackers_.size(); ++v) {
        const auto& cam = now.cameras[v];
        const cv::Mat frame = ToBgr(cam.native.rgb.empty() ? cam.image : cam.native, o_.upscale);
        for (size_t i = 0; i < trackers_[v].size(); ++i) {
          cv::Rect box = boxes_[v][i];
          if (trackers_[v][i]->update(frame, box)) {  // lost: keep the last position
            boxes_[v][i] = box;
            // d_0 moved by the box's displacement since the first frame
            const Point& d0 = task_.cameras[v].start_points[i];
            points_[v][i] = {d0[0] + (box.x - init_[v][i].x) / scale_, d0[1] + (box.y - init_[v][i].y) / scale_};
          }
        }
      }
    }
    first_ = false;
    const int H = now.cameras[0].image.height, W = now.cameras[0].image.width;
    return FromPoints(points_, task_, H, W);
  }

  std::string name() const override { return "tracker"; }

 private:
  double ToNative(double x) const { return scale_ * x + (scale_ - 1) / 2; }

  TrackerOptions o_;
  task::Task task_;
  std::vector<std::vector<cv::Ptr<cv::TrackerMIL>>> trackers_;
  std::vector<std::vector<cv::Rect>> boxes_, init_;
  std::vector<std::vector<Point>> points_;
  double scale_ = 1;
  bool first_ = true;
};

// --- oracle ----------------------------------------------------------------

class OracleEstimator : public PointEstimator {
 public:
  explicit OracleEstimator(TruthFunction truth) : truth_(std::move(truth)) {}
  void Begin(const robot::Observation& first, const task::Task& task) override {
    VMPC_CHECK(first.cameras.size() == task.cameras.size(), "oracle: the robot has ", first.cameras.size(),
               " cameras but the task ", task.cameras.size());
    task_ = task;
  }
  Estimates Estimate(const robot::Observation& now) override {
    const auto pts = truth_(now);
    VMPC_CHECK(pts.size() == task_.cameras.size() && static_cast<int>(pts[0].size()) == task_.num_points(),
               "oracle: the truth has ", pts.size(), " cameras, the task ", task_.cameras.size());
    return FromPoints(pts, task_, now.cameras[0].image.height, now.cameras[0].image.width);
  }
  std::string name() const override { return "oracle"; }

 private:
  TruthFunction truth_;
  task::Task task_;
};

}  // namespace

std::vector<double> LambdaWeights(const std::vector<double>& errors, double epsilon) {
  VMPC_CHECK(epsilon > 0, "lambda: epsilon must be > 0 (it keeps the weights finite at zero error), got ", epsilon);
  std::vector<double> w;
  double sum = 0;
  for (double e : errors) {
    VMPC_CHECK(e >= 0 && std::isfinite(e), "lambda: photometric errors must be finite and >= 0, got ", e);
    w.push_back(1.0 / (e + epsilon));
    sum += w.back();
  }
  for (double& x : w) x /= sum;
  return w;
}

std::unique_ptr<PointEstimator> MakeRegistrationEstimator(registration::Registration& r,
                                                          RegistrationEstimatorOptions o) {
  return std::make_unique<RegistrationEstimator>(r, o);
}
std::unique_ptr<PointEstimator> MakePropagationEstimator(predictor::Predictor& p, std::uint64_t seed) {
  return std::make_unique<PropagationEstimator>(p, seed);
}
std::unique_ptr<PointEstimator> MakeTrackerEstimator(TrackerOptions o) { return std::make_unique<TrackerEstimator>(o); }
std::unique_ptr<PointEstimator> MakeOracleEstimator(TruthFunction truth) {
  return std::make_unique<OracleEstimator>(std::move(truth));
}

TruthFunction SimObjectTruth(robot::Robot& robot, int object) {
  robot::SimPrivileged* sim = robot.privileged();
  VMPC_CHECK(sim != nullptr, "--cost oracle needs the simulation's true object positions; robot '", robot.name(),
             "' has none (use registration, propagation or tracker)");
  return [sim, object](const robot::Observation&) {
    std::vector<std::vector<Point>> out;
    for (const auto& cam : sim->ObjectPixels()) out.push_back({cam[object]});
    return out;
  };
}

at::Tensor ImageTensor(const viz::Image& im) {
  auto t = torch::from_blob(const_cast<std::uint8_t*>(im.rgb.data()), {im.height, im.width, 3}, torch::kUInt8);
  return t.permute({2, 0, 1}).to(torch::kFloat32).div(255.0).contiguous();
}

at::Tensor ObservationTensor(const robot::Observation& obs) {
  std::vector<at::Tensor> v;
  for (const auto& c : obs.cameras) v.push_back(ImageTensor(c.image));
  return torch::stack(v);
}

}  // namespace vmpc::deploy
