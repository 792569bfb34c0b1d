// Planning time per replan on this machine and where it goes (SPEC section 7,
// issue "CEM visual MPC"): registration of the current frame to the start and
// goal images (once per real step, M = 2V = 4 pairs), the predictor rolling
// out every CEM sample (in batches), the cost (expected distances), and the
// rest (sampling, refit).  Untrained models of the small and the paper
// configs (the time does not depend on the weights), two cameras, 48×64.
//
//   build/bin/bench_planning [--threads N] [--paper 0|1]
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <cstring>

#include "vmpc/core/process.h"
#include "vmpc/deploy/estimators.h"
#include "vmpc/deploy/predictor_cost.h"
#include "vmpc/predictor/learned_predictor.h"
#include "vmpc/registration/learned_registration.h"

using namespace vmpc;
using Clock = std::chrono::steady_clock;
static double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

int main(int argc, char** argv) {
  int threads = 0, paper = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--paper")) paper = std::atoi(argv[i + 1]);
  }
  ProcessOptions p;
  p.num_threads = threads;
  p.log_level = "warn";
  const int used = SetUpProcess(p);
  std::printf("planning on %d threads, 2 cameras, 48x64, horizon 15 (5 macro-actions x 3)\n\n", used);
  std::printf("| predictor | registration | CEM samples | replan s | registration s | predict s | cost s | sampling+refit s "
              "| per sample ms |\n|---|---|---:|---:|---:|---:|---:|---:|---:|\n");

  predictor::PredictorRunInfo info;
  info.camera_names = {"front", "side"};
  for (int k = 0; k < 4; ++k) info.stats.action_std[k] = 0.03;
  for (int k = 0; k < 5; ++k) info.stats.state_std[k] = 0.1;
  struct Config {
    const char* name;
    predictor::VideoPredictorOptions pred;
    const char* reg_name;
    registration::RegistrationNetOptions reg;
  };
  std::vector<Config> configs = {
      {"small", predictor::VideoPredictorOptions(2, 48, 64).encoder_widths({8, 16, 32}).encoder_lstm({0, 1, 1})
                    .decoder_widths({16, 8}).num_flows(1),
       "small", registration::RegistrationNetOptions().down_widths({16, 32, 64}).up_widths({32, 16, 8})}};
  if (paper)
    configs.push_back({"paper", predictor::VideoPredictorOptions(2, 48, 64).encoder_widths({32, 64, 128})
                                    .encoder_lstm({1, 1, 1}).decoder_widths({64, 32}).kernel_size(5).num_flows(4),
                       "paper", registration::RegistrationNetOptions()});
  for (const Config& c : configs) {
    torch::manual_seed(0);
    predictor::LearnedPredictor pred(predictor::VideoPredictor(c.pred), info, torch::kCPU);
    pred.net()->eval();
    registration::LearnedRegistration reg(registration::RegistrationNet(c.reg), {info.camera_names, 48, 64},
                                          torch::kCPU);
    // a task: start and goal images, one designated point per camera
    task::Task task;
    robot::Observation first, now;
    for (const auto& name : info.camera_names) {
      viz::Image a(48, 64, {60, 60, 60}), b(48, 64, {60, 60, 60});
      for (int y = 20; y < 28; ++y)
        for (int x = 10; x < 18; ++x) a.at(y, x)[0] = b.at(y, x + 30)[0] = 250;
      task.cameras.push_back({name, b, {{44, 24}}, a, {{14, 24}}});
      first.cameras.push_back({name, a, {}, 0});
      now.cameras.push_back({name, a, {}, 0});
    }
    auto est = deploy::MakeRegistrationEstimator(reg);
    est->Begin(first, task);
    for (const std::vector<int>& samples : {std::vector<int>{400, 200, 200}, std::vector<int>{200, 100, 100}}) {
      planning::CemOptions co;
      co.samples = samples;
      co.elite_fraction = samples[1] >= 200 ? 0.05 : 0.1;
      planning::CemPlanner cem(co);
      deploy::PredictorCost cost(pred, co, {});
      const at::Tensor ctx = torch::stack({deploy::ObservationTensor(now), deploy::ObservationTensor(now)});
      // warm-up: the first predictor calls create oneDNN primitives and grow the allocator
      est->Estimate(now);
      {
        deploy::PredictorCost warm(pred, co, {});
        warm.Set(torch::stack({deploy::ObservationTensor(now), deploy::ObservationTensor(now)}), {}, est->Estimate(now), 0);
        Eigen::MatrixXd x = Eigen::MatrixXd::Zero(200, cem.dimension());
        Eigen::VectorXd c(200);
        warm.Evaluate(x, c);
      }
      auto t0 = Clock::now();
      const deploy::Estimates e = est->Estimate(now);
      const double reg_s = Since(t0);
      cost.Set(ctx, {}, e, 0);
      cost.timings().Clear();
      t0 = Clock::now();
      cem.Plan(cost);
      const double plan_s = Since(t0);
      const auto& t = cost.timings();
      const int total = samples[0] + samples[1] + samples[2];
      std::printf("| %s | %s | %d+%d+%d | %.2f | %.3f | %.2f | %.2f | %.3f | %.2f |\n", c.name, c.reg_name, samples[0],
                  samples[1], samples[2], plan_s + reg_s, reg_s, t.predict, t.cost, plan_s - t.predict - t.cost,
                  1000 * plan_s / total);
      std::fflush(stdout);
      if (std::strcmp(c.name, "paper") == 0) break;  // ~2 min a replan: once is enough
    }
  }
  return 0;
}
