// Video predictor speed on this machine, for the small and the paper config,
// on the trainer's and the planner's calls (no masks kept; the planner's
// weights channels-last, no frames returned): training samples/s (batch 16,
// 17 frames), planner rollouts/s (batch 200, horizon 15), the model's FLOPs
// per predicted frame (from the layer shapes), the achieved GFLOP/s, and the
// machine's own matrix-multiply GFLOP/s in the same run; and one full CEM
// replan (800 rollouts × 15 steps for each of 2 cameras).
//
//   build/bin/bench_predictor [--threads N] [--repeats 3] [--profile DIR] [--paper 0|1]
//
// --profile DIR writes one inference call per config as a Chrome trace
// (DIR/<config>_inference.json: chrome://tracing or ui.perfetto.dev).
#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "vmpc/predictor/video_predictor.h"
#include "vmpc/runtime/runtime.h"

using namespace vmpc;
using namespace vmpc::predictor;
using Clock = std::chrono::steady_clock;

static double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

static VideoPredictorOptions Small() {
  return VideoPredictorOptions(2, 48, 64).encoder_widths({8, 16, 32}).encoder_lstm({0, 1, 1}).decoder_widths({16, 8}).num_flows(1);
}
static VideoPredictorOptions Paper() {
  return VideoPredictorOptions(2, 48, 64).encoder_widths({32, 64, 128}).encoder_lstm({1, 1, 1}).decoder_widths({64, 32}).kernel_size(5).num_flows(4);
}

static RolloutInput Input(int64_t N, int64_t T, bool train) {
  RolloutInput in;
  in.context = torch::rand({N, 2, 3, 48, 64});
  in.camera = torch::arange(N, torch::kLong) % 2;
  in.state = torch::randn({N, 5});
  in.actions = torch::randn({N, T, 4});
  in.distributions = torch::full({N, 2, 48, 64}, 1.0 / (48 * 64));
  in.keep_masks = false;  // neither the trainer nor the planner keeps them
  if (train) {
    in.targets = torch::rand({N, T, 3, 48, 64});
    in.target_states = torch::randn({N, T, 5});
    in.teacher_forcing = 0.5;
  } else {
    in.keep_frames = false;  // the planner's cost reads distributions only (PredictorInput::want_frames)
  }
  return in;
}

int main(int argc, char** argv) {
  int threads = 0, repeats = 3;
  std::string profile;
  int paper = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--repeats")) repeats = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--profile")) profile = argv[i + 1];
    if (!std::strcmp(argv[i], "--paper")) paper = std::atoi(argv[i + 1]);
  }

  ProcessOptions p;
  p.num_threads = threads;
  p.log_level = "warn";
  const int used = SetUpProcess(p);

  // the machine: fp32 matrix multiply, 1024^3
  auto a = torch::rand({1024, 1024}), b = torch::rand({1024, 1024});
  torch::mm(a, b);
  auto t = Clock::now();
  for (int i = 0; i < 10; ++i) torch::mm(a, b);
  const double matmul = 10 * 2.0 * 1024 * 1024 * 1024 / Since(t) / 1e9;
  // and a large 3x3 convolution (oneDNN, which may use wider vector units
  // than the BLAS kernels OpenBLAS is pinned to here: OPENBLAS_CORETYPE)
  auto x = torch::rand({32, 64, 48, 64}), w = torch::rand({64, 64, 3, 3});
  torch::conv2d(x, w, {}, 1, 1);
  t = Clock::now();
  for (int i = 0; i < 5; ++i) torch::conv2d(x, w, {}, 1, 1);
  const double conv = 5 * 2.0 * 32 * 64 * 64 * 9 * 48 * 64 / Since(t) / 1e9;
  std::printf("video predictor on %d threads; fp32 matmul 1024^3: %.1f GFLOP/s; conv 3x3 64->64 at 48x64, batch 32: "
              "%.1f GFLOP/s\n\n", used, matmul, conv);
  std::printf("| config | MFLOP/frame | train samples/s (B=16, 17 frames) | rollouts/s (B=200, T=15) | inference GFLOP/s | "
              "vs matmul | vs conv | CEM replan (800 x 15 x 2 cams) |\n|---|---:|---:|---:|---:|---:|---:|---:|\n");
  std::vector<std::pair<const char*, VideoPredictorOptions>> configs = {{"small", Small()}};
  if (paper) configs.emplace_back("paper", Paper());
  for (const auto& [name, opts] : configs) {
    torch::manual_seed(0);
    VideoPredictor net(opts);
    const double flop = 2.0 * net->MacsPerFrame();
    torch::optim::Adam adam(net->parameters(), 1e-3);
    // training: 16 windows × 2 cameras = 32 sequences, 15 predicted frames
    auto train_in = Input(32, 15, true);
    auto step = [&] {
      auto out = net->forward(train_in);
      auto loss = (out.frames - train_in.targets).abs().mean() + 1e-3 * out.flow_tv + 1e-3 * out.kl;
      adam.zero_grad();
      loss.backward();
      adam.step();
    };
    step();
    t = Clock::now();
    for (int r = 0; r < repeats; ++r) step();
    const double train_sps = 16.0 * repeats / Since(t);
    // inference: 200 rollouts of one camera
    torch::NoGradGuard g;
    net->eval();
    for (auto& p : net->parameters())  // the planner's layout (LearnedPredictor)
      if (p.dim() == 4) p.set_data(p.contiguous(torch::MemoryFormat::ChannelsLast));
    auto infer_in = Input(200, 15, false);
    net->forward(infer_in);
    t = Clock::now();
    for (int r = 0; r < repeats; ++r) net->forward(infer_in);
    const double secs = Since(t) / repeats;
    const double rollouts = 200 / secs;
    const double gflops = 200 * 16 * flop / secs / 1e9;  // 15 predicted + 1 warm-up step
    const double replan = 2 * 800 / rollouts;
    if (!profile.empty()) {
      std::filesystem::create_directories(profile);
      torch::autograd::profiler::RecordProfile guard(profile + "/" + name + "_inference.json");
      net->forward(infer_in);
    }
    std::printf("| %s | %.1f | %.1f | %.0f | %.1f | %.0f%% | %.0f%% | %.1f s |\n", name, flop / 1e6, train_sps, rollouts,
                gflops, 100 * gflops / matmul, 100 * gflops / conv, replan);
    std::fflush(stdout);
  }
  return 0;
}
