// The simulator as the model: one replan's worth of SimPredictor calls (the
// CEM populations 400/200/200 = 800 samples and 200/100/100 = 400, horizon
// 15, calls of at most 200 samples as the planning cost batches them) for 1
// and 2 workers, and where the time goes (copying the live state, physics,
// ray casts, projection + splatting).  The scene of
// configs/benchmark/sim_push_cpu.toml (front camera, 3 objects of 4 cm).
//
//   build/bin/bench_sim_predictor [--repeats 2]
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "vmpc/core/random.h"
#include "vmpc/flow/warp.h"
#include "vmpc/runtime/runtime.h"
#include "vmpc/deploy/sim_predictor.h"
#include "vmpc/sim/sim_robot.h"

using namespace vmpc;
using Clock = std::chrono::steady_clock;

static double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

int main(int argc, char** argv) {
  int repeats = 2;
  for (int i = 1; i + 1 < argc; i += 2)
    if (!std::strcmp(argv[i], "--repeats")) repeats = std::atoi(argv[i + 1]);
  ProcessOptions process;
  process.log_level = "warn";
  process.num_threads = 1;
  SetUpProcess(process);

  sim::SimRobotOptions o;
  o.scene.cameras.resize(1);  // front
  o.scene.objects.count = 3;
  o.scene.objects.width = 0.04;
  o.start_near_object = 0;
  auto robot = sim::MakeSimRobot(o);
  robot->Reset(3);
  const auto px = robot->privileged()->ObjectPixels()[0][0];
  const int H = robot->image_height(), W = robot->image_width(), T = 15;

  auto run = [&](int samples, int workers, deploy::SimPredictorTimes& parts) {
    deploy::SimPredictor model(*robot, {workers});
    double total = 0;
    for (int done = 0; done < samples; done += 200) {
      const int64_t B = std::min(200, samples - done);
      predictor::PredictorInput in;
      in.context = torch::zeros({1, 2, 1, 3, H, W}).expand({B, 2, 1, 3, H, W});
      in.state = torch::zeros({B, 5});
      auto gen = at::make_generator<at::CPUGeneratorImpl>(static_cast<uint64_t>(done));
      in.actions = at::randn({B, T, 4}, gen) * torch::tensor({0.035, 0.035, 0.08, 0.17}).reshape({1, 1, 4});
      auto points = torch::tensor({px[0], px[1], 40.0, 30.0}, torch::kFloat32).reshape({1, 2, 2});
      in.distributions = flow::SplatPoints(points, H, W).unsqueeze(0).expand({B, 1, 2, H, W});
      const auto t0 = Clock::now();
      model.Predict(in);
      total += Since(t0);
      const auto& p = model.last_times();
      parts.copy += p.copy;
      parts.physics += p.physics;
      parts.rays += p.rays;
      parts.splat += p.splat;
    }
    return total;
  };

  std::printf("SimPredictor: one replan's calls (batches of <= 200 samples, horizon %d, 1 camera, 2 distributions), "
              "%d+%d MuJoCo steps per action; best of %d\n\n", T, o.substeps, o.settle_steps, repeats);
  std::printf("| samples per replan | workers | s per replan | rollouts/s | copy | physics | rays | splat |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (int samples : {800, 400})
    for (int workers : {1, 2}) {
      double best = 1e30;
      deploy::SimPredictorTimes best_parts;
      for (int r = 0; r < repeats; ++r) {
        deploy::SimPredictorTimes parts;
        const double s = run(samples, workers, parts);
        if (s < best) {
          best = s;
          best_parts = parts;
        }
      }
      const double sum = best_parts.copy + best_parts.physics + best_parts.rays + best_parts.splat;
      std::printf("| %d | %d | %.2f | %.0f | %.0f%% | %.0f%% | %.1f%% | %.1f%% |\n", samples, workers, best,
                  samples / best, 100 * best_parts.copy / sum, 100 * best_parts.physics / sum,
                  100 * best_parts.rays / sum, 100 * best_parts.splat / sum);
    }
  std::printf("\n(copy, physics and splat are summed over the workers' threads; shares of their sum)\n");
  return 0;
}
