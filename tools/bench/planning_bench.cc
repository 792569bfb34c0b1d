// Planning time per replan on this machine and where it goes (docs/design.md section 7,
// issue "CEM visual MPC"): registration of the current frame to the start and
// goal images (once per real step, M = 2V = 4 pairs), the predictor rolling
// out every CEM sample (in batches), the cost (expected distances), and the
// rest (sampling, refit).  Untrained models of the small and the paper
// configs (the time does not depend on the weights), two cameras, 48×64.
//
// Each row runs with each predictor batch of --batches (CEM samples per
// predictor call, cost.batch): the batch size changes the speed, not the result.
//
// --floor 1 adds a model far too small to predict anything (widths 2/2/2,
// no conv-LSTM): what is left of its time is the per-step work at full
// resolution that no choice of widths removes (masks, flows, warps,
// compositing, renormalisation).
//
//   build/bin/bench_planning [--threads N] [--paper 0|1] [--floor 0|1] [--batches 200,50]
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <cstring>

#include "vmpc/deploy/estimators.h"
#include "vmpc/deploy/predictor_cost.h"
#include "vmpc/predictor/learned_predictor.h"
#include "vmpc/registration/learned_registration.h"
#include "vmpc/robot/workspace.h"
#include "vmpc/runtime/runtime.h"

using namespace vmpc;
using Clock = std::chrono::steady_clock;
static double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

int main(int argc, char** argv) {
  int threads = 0, paper = 1, floor = 0;
  std::vector<int> batches = {200};
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--paper")) paper = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--floor")) floor = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--batches")) {
      batches.clear();
      for (const char* p = argv[i + 1]; *p;) {
        batches.push_back(std::atoi(p));
        while (*p && *p != ',') ++p;
        if (*p == ',') ++p;
      }
    }
  }
  ProcessOptions p;
  p.num_threads = threads;
  p.log_level = "warn";
  const int used = SetUpProcess(p);
  std::printf("planning on %d threads, 2 cameras, 48x64, horizon 15 (5 macro-actions x 3)\n\n", used);
  std::printf("| predictor | registration | CEM samples | batch | replan s | registration s | predict s | cost s | "
              "sampling+refit s | per sample ms |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");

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
  const auto small_registration = registration::RegistrationNetOptions().down_widths({16, 32, 64}).up_widths({32, 16, 8});
  std::vector<Config> configs = {
      {"small", predictor::VideoPredictorOptions(2, 48, 64).encoder_widths({8, 16, 32}).encoder_lstm({0, 1, 1})
                    .decoder_widths({16, 8}).num_flows(1),
       "small", small_registration}};
  if (floor)
    configs.push_back({"floor", predictor::VideoPredictorOptions(2, 48, 64).encoder_widths({2, 2, 2}).encoder_lstm({0, 0, 0})
                                    .decoder_widths({2, 2}).num_flows(1),
                       "small", small_registration});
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
    // the paper config: ~2 min a replan, so once (800 samples, the first batch size)
    const bool once = std::strcmp(c.name, "paper") == 0;
    std::vector<std::vector<int>> sample_sets = {{400, 200, 200}, {200, 100, 100}};
    std::vector<int> sizes = batches;
    if (once) sample_sets.resize(1), sizes.resize(1);
    for (const std::vector<int>& samples : sample_sets)
    for (const int batch : sizes) {
      planning::CemOptions co;
      const robot::Workspace ws;  // the simulator's action space
      co.action_low.assign(ws.action_low.begin(), ws.action_low.end());
      co.action_high.assign(ws.action_high.begin(), ws.action_high.end());
      co.samples = samples;
      co.elite_fraction = samples[1] >= 200 ? 0.05 : 0.1;
      planning::CemPlanner cem(co);
      deploy::PredictorCostOptions po;
      po.batch = batch;
      deploy::PredictorCost cost(pred, co, po);
      const at::Tensor ctx = torch::stack({deploy::ObservationTensor(now), deploy::ObservationTensor(now)});
      // warm-up: the first predictor calls create oneDNN primitives and grow the allocator
      est->Estimate(now);
      {
        deploy::PredictorCost warm(pred, co, po);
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
      std::printf("| %s | %s | %d+%d+%d | %d | %.2f | %.3f | %.2f | %.2f | %.3f | %.2f |\n", c.name, c.reg_name,
                  samples[0], samples[1], samples[2], batch, plan_s + reg_s, reg_s, t.predict, t.cost,
                  plan_s - t.predict - t.cost, 1000 * plan_s / total);
      std::fflush(stdout);
    }
  }
  return 0;
}
