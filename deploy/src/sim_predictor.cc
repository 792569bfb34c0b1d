#include "vmpc/deploy/sim_predictor.h"

#include <mujoco/mujoco.h>
#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

#include "vmpc/core/clock.h"
#include "vmpc/core/error.h"
#include "vmpc/flow/warp.h"
#include "vmpc/sim/sim_robot.h"

namespace vmpc::deploy {
namespace {


// A pixel that carries mass, tied to the point of the scene the camera sees
// through it: `body` < 0 stays put (the table, or no hit).
struct Anchor {
  int pixel = 0;  // y * W + x
  int body = -1;
  double local[3] = {0, 0, 0};  // in the body's frame
};

// Bilinear splat of `mass` at (x, y) into an H×W map; what falls outside is dropped.
void Splat(float* map, int H, int W, double x, double y, float mass) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
  const double ax = x - fx, ay = y - fy;
  const double w[4] = {(1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay};
  const int xs[4] = {x0, x0 + 1, x0, x0 + 1}, ys[4] = {y0, y0, y0 + 1, y0 + 1};
  for (int i = 0; i < 4; ++i)
    if (xs[i] >= 0 && xs[i] < W && ys[i] >= 0 && ys[i] < H && w[i] > 0)
      map[ys[i] * W + xs[i]] += static_cast<float>(w[i]) * mass;
}

}  // namespace

struct SimPredictor::Impl {
  const robot::Robot& robot;
  const sim::SimWorld& world;
  SimPredictorOptions options;
  const mjModel* m = nullptr;
  std::vector<mjData*> data;  // one per worker
  std::vector<int> cameras;
  int H = 0, W = 0;

  Impl(const robot::Robot& r, const sim::SimWorld& w, SimPredictorOptions o) : robot(r), world(w), options(o) {
    m = world.mj_model();
    for (int i = 0; i < options.workers; ++i) data.push_back(mj_makeData(m));
    cameras = world.camera_ids();
    H = robot.image_height();
    W = robot.image_width();
  }
  ~Impl() {
    for (mjData* d : data) mj_deleteData(d);
  }

  // The robot's own bodies: neither the world (the table) nor a free object.
  bool IsRobotBody(int b) const {
    if (b <= 0) return false;
    return !(m->body_jntnum[b] == 1 && m->jnt_type[m->body_jntadr[b]] == mjJNT_FREE);
  }

  // The anchors of camera `c`: one ray per pixel in `pixels`, from the live scene.
  std::vector<Anchor> CastRays(int c, const std::vector<int>& pixels) const {
    const mjData* live = world.mj_data();
    const int cam = cameras[c];
    const mjtNum* pos = &live->cam_xpos[3 * cam];
    const mjtNum* xmat = &live->cam_xmat[9 * cam];
    const double f = 0.5 * H / std::tan(0.5 * m->cam_fovy[cam] * M_PI / 180.0);
    std::vector<Anchor> anchors;
    anchors.reserve(pixels.size());
    for (int p : pixels) {
      Anchor a;
      a.pixel = p;
      const int x = p % W, y = p / W;
      // the inverse of ProjectPoint: camera axes are the columns of xmat, the camera looks along −z
      const double cam_dir[3] = {(x + 0.5 - 0.5 * W) / f, (0.5 * H - y - 0.5) / f, -1.0};
      mjtNum dir[3];
      for (int i = 0; i < 3; ++i) dir[i] = xmat[3 * i] * cam_dir[0] + xmat[3 * i + 1] * cam_dir[1] + xmat[3 * i + 2] * cam_dir[2];
      // the first surface along the ray that is not the robot's: the arm passes in front of objects
      // but never carries their mass away (the designated points are on objects)
      mjtNum from[3] = {pos[0], pos[1], pos[2]};
      int exclude = -1, body = -1;
      for (int hop = 0; hop < 8; ++hop) {
        int geom = -1;
        const mjtNum dist = mj_ray(m, live, from, dir, nullptr, 1, exclude, &geom);
        if (dist < 0 || geom < 0) break;
        for (int i = 0; i < 3; ++i) from[i] += dist * dir[i];
        const int b = m->geom_bodyid[geom];
        if (!IsRobotBody(b)) {
          body = b;
          break;
        }
        exclude = b;
      }
      if (body > 0) {
        a.body = body;
        const mjtNum* bx = &live->xpos[3 * body];
        const mjtNum* br = &live->xmat[9 * body];  // world = R · local
        double rel[3];
        for (int i = 0; i < 3; ++i) rel[i] = from[i] - bx[i];
        for (int j = 0; j < 3; ++j) a.local[j] = br[j] * rel[0] + br[3 + j] * rel[1] + br[6 + j] * rel[2];
      }
      anchors.push_back(a);
    }
    return anchors;
  }
};

SimPredictor::SimPredictor(const robot::Robot& robot, SimPredictorOptions options) {
  const sim::SimWorld* world = sim::AsSimWorld(robot);
  VMPC_CHECK(world != nullptr, "--predictor sim needs the simulated robot, but the robot is '", robot.name(),
             "'; use a learned predictor run folder with --robot ", robot.name());
  VMPC_CHECK(options.workers >= 1 && options.workers <= 64, "sim predictor: workers must be in [1, 64], got ",
             options.workers);
  impl_ = std::make_unique<Impl>(robot, *world, options);
}

SimPredictor::~SimPredictor() = default;

std::vector<std::string> SimPredictor::camera_names() const { return impl_->robot.camera_names(); }
int SimPredictor::image_height() const { return impl_->H; }
int SimPredictor::image_width() const { return impl_->W; }

predictor::PredictorOutput SimPredictor::Predict(const predictor::PredictorInput& in) {
  Impl& s = *impl_;
  const int V = static_cast<int>(s.cameras.size()), H = s.H, W = s.W;
  predictor::ValidatePredictorInput(in, V, H, W);
  const int64_t B = in.context.size(0), T = in.actions.size(1);
  const int64_t K = in.distributions.defined() ? in.distributions.size(2) : 0;
  times_ = {};

  const at::Tensor actions = in.actions.to(torch::kCPU, torch::kFloat64).contiguous();
  at::Tensor dist;
  std::vector<std::vector<Anchor>> anchors(V);
  if (K > 0) {
    dist = in.distributions.to(torch::kCPU, torch::kFloat32).contiguous();
    // the pixels with mass in any sample or map, each cast once
    const auto t0 = SteadyClock::now();
    const at::Tensor any = (dist != 0).any(2).any(0).reshape({V, H * W});
    for (int c = 0; c < V; ++c) {
      const at::Tensor idx = any[c].nonzero().reshape({-1}).to(torch::kInt32).contiguous();
      const std::vector<int> pixels(idx.data_ptr<int>(), idx.data_ptr<int>() + idx.numel());
      anchors[c] = s.CastRays(c, pixels);
    }
    times_.rays = SecondsSince(t0);
  }

  at::Tensor out_dist = K > 0 ? torch::zeros({B, T, V, K, H, W}, torch::kFloat32) : at::Tensor();
  at::Tensor states = torch::zeros({B, T, 5}, torch::kFloat32);
  const sim::SimWorld::Control control = s.world.control();
  const mjData* live = s.world.mj_data();

  std::vector<SimPredictorTimes> worker_times(s.data.size());
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&](int w) {
    try {
      mjData* d = s.data[w];
      SimPredictorTimes& tm = worker_times[w];
      const double* act = actions.data_ptr<double>();
      float* st = states.data_ptr<float>();
      const float* src = K > 0 ? dist.data_ptr<float>() : nullptr;
      float* dst = K > 0 ? out_dist.data_ptr<float>() : nullptr;
      const int64_t HW = static_cast<int64_t>(H) * W;
      // sample b on worker b % workers: each sample is computed alone, so the
      // result does not depend on the worker count
      for (int64_t b = w; b < B; b += static_cast<int64_t>(s.data.size())) {
        auto t0 = SteadyClock::now();
        mj_copyData(d, s.m, live);
        sim::SimWorld::Control c = control;
        tm.copy += SecondsSince(t0);
        for (int64_t t = 0; t < T; ++t) {
          t0 = SteadyClock::now();
          const double* a = act + (b * T + t) * 4;
          s.world.StepPhysics(d, c, {a[0], a[1], a[2], a[3]});
          const robot::State state = s.world.StateOf(d, c);
          for (int k = 0; k < 5; ++k) st[(b * T + t) * 5 + k] = static_cast<float>(state[k]);
          tm.physics += SecondsSince(t0);
          if (K == 0) continue;
          t0 = SteadyClock::now();
          for (int v = 0; v < V; ++v) {
            const int cam = s.cameras[v];
            for (const Anchor& an : anchors[v]) {
              double xy[2] = {static_cast<double>(an.pixel % W), static_cast<double>(an.pixel / W)};
              bool visible = true;
              if (an.body >= 0) {
                const mjtNum* bx = &d->xpos[3 * an.body];
                const mjtNum* br = &d->xmat[9 * an.body];
                double p[3];
                for (int i = 0; i < 3; ++i)
                  p[i] = bx[i] + br[3 * i] * an.local[0] + br[3 * i + 1] * an.local[1] + br[3 * i + 2] * an.local[2];
                visible = sim::ProjectPoint(p, &d->cam_xpos[3 * cam], &d->cam_xmat[9 * cam], s.m->cam_fovy[cam], H, W, xy);
              }
              if (!visible) continue;
              for (int64_t k = 0; k < K; ++k) {
                const float mass = src[((b * V + v) * K + k) * HW + an.pixel];
                if (mass == 0) continue;
                Splat(dst + (((b * T + t) * V + v) * K + k) * HW, H, W, xy[0], xy[1], mass);
              }
            }
          }
          tm.splat += SecondsSince(t0);
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  };
  const int workers = static_cast<int>(std::min<int64_t>(static_cast<int64_t>(s.data.size()), std::max<int64_t>(B, 1)));
  if (workers == 1) {
    work(0);
  } else {
    std::vector<std::thread> threads;
    for (int w = 0; w < workers; ++w) threads.emplace_back(work, w);
    for (auto& th : threads) th.join();
  }
  if (error) std::rethrow_exception(error);
  for (const auto& tm : worker_times) {
    times_.copy += tm.copy;
    times_.physics += tm.physics;
    times_.splat += tm.splat;
  }

  predictor::PredictorOutput out;
  out.states = states;
  if (K > 0) out.distributions = flow::Renormalize(out_dist);
  // no rendering: the costs read only the distributions (see the header)
  out.frames = in.context.select(1, 1).unsqueeze(1).expand({B, T, V, 3, H, W});
  return out;
}

}  // namespace vmpc::deploy
