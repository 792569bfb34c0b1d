// The vmpc side of tools/bench/vs_pytorch.sh (issue "Throughput"): the
// predictor of a run folder timed on the planner's and the trainer's shapes,
// and the reference outputs that tools/bench/pytorch_twin.py checks itself
// against.  The workloads are defined here and, once more in Python, in
// pytorch_twin.py; keep the two equal.
//
//   plan<S>   S samples (S x V sequences for V cameras), horizon 15, one pixel
//             distribution, no masks and no frames returned, no autograd: the
//             planner's call, with the planner's network (LearnedPredictor:
//             convolution weights channels-last)
//   gemm<n>   one float32 n x n x n matrix multiply (the machine's ceiling)
//   train<B>  B trajectories (B x V sequences), the training window (2 context +
//             15 predicted frames), two object distributions, the trainer's
//             weight layout, forward + backward + Adam:
//             L1 + 1e-3 flow TV + 1e-3 state MSE + 2e-3 expected distance + 1e-3 KL
//
//   build/bin/bench_vs_pytorch --run models/sim_push/predictor --time plan400,plan200,train16 [--repeats 5] [--threads 2]
//   build/bin/bench_vs_pytorch --run models/sim_push/predictor --export /tmp/check.pt
//
// --time prints "macs <multiply-adds per predicted frame>", then one line per
// workload: "<workload> <seconds per call, best of --repeats>";
// --profile PREFIX writes one more call of each as PREFIX.<workload>.json.
// --export writes the inputs and outputs of one small call of each kind
// (torch::pickle_save of a dict; torch.load in Python reads it).
// --make-run DIR --config FILE [--cameras V] writes a run folder of the
// config's [model] with seeded random weights (seed 0) and unit normalisation:
// a model no data has been trained for yet, timed like any other.
//
//   build/bin/bench_vs_pytorch --make-run /tmp/small --config configs/train/predictor_small.toml --cameras 2
#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "vmpc/config/config_reader.h"
#include "vmpc/config/fields.h"
#include "vmpc/core/image.h"
#include "vmpc/flow/warp.h"
#include "vmpc/predictor/learned_predictor.h"
#include "vmpc/runtime/runtime.h"

using namespace vmpc;
using namespace vmpc::predictor;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int64_t kHorizon = 15;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Inputs from a seeded CPU generator: the same tensors on every run.
RolloutInput Input(const VideoPredictor& net, int64_t N, int64_t K, bool train, uint64_t seed) {
  const int64_t H = net->options.height(), W = net->options.width(), V = net->options.num_cameras();
  auto gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  auto f = torch::TensorOptions().dtype(torch::kFloat32);
  RolloutInput in;
  in.context = at::rand({N, 2, 3, H, W}, gen, f);
  in.camera = torch::arange(N, torch::kLong) % V;  // the cameras of a trajectory, side by side
  in.state = at::randn({N, 5}, gen, f);
  in.actions = at::randn({N, kHorizon, 4}, gen, f);
  auto points = at::rand({N, K, 2}, gen, f) * torch::tensor({float(W - 1), float(H - 1)});
  in.distributions = flow::SplatPoints(points, H, W);
  in.keep_masks = false;
  in.keep_frames = train;  // the planner's cost reads distributions only (PredictorInput::want_frames)
  if (train) {
    in.targets = at::rand({N, kHorizon, 3, H, W}, gen, f);
    in.target_states = at::randn({N, kHorizon, 5}, gen, f);
    in.teacher_forcing = 0;  // the campaign's schedule is past its last true frame (schedule_k 1200)
  }
  return in;
}

torch::Tensor Goals(int64_t N, int64_t K, int64_t H, int64_t W, uint64_t seed) {
  auto gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  return at::rand({N, kHorizon, K, 2}, gen, torch::TensorOptions().dtype(torch::kFloat32)) *
         torch::tensor({float(W - 1), float(H - 1)});
}

torch::Tensor Loss(const RolloutInput& in, const RolloutOutput& out, const torch::Tensor& goals) {
  const int64_t N = out.distributions.size(0), T = out.distributions.size(1), K = out.distributions.size(2);
  const int64_t H = out.distributions.size(3), W = out.distributions.size(4);
  auto object =
      flow::ExpectedDistance(out.distributions.reshape({N * T, K, H, W}), goals.reshape({N * T, K, 2})).mean();
  return (out.frames - in.targets).abs().mean() + 1e-3 * out.flow_tv +
         1e-3 * (out.states - in.target_states).pow(2).mean() + 2e-3 * object + 1e-3 * out.kl;
}

int BenchFail(const std::string& what) {
  std::fprintf(stderr, "bench_vs_pytorch: %s\n", what.c_str());
  return 2;
}

int Main(int argc, char** argv) {
  std::string run, time_list, export_path, profile, make_run, config;
  int threads = 0, repeats = 5, cameras = 1;
  for (int i = 1; i < argc; ++i) {
    auto value = [&](const char* flag) -> const char* {
      if (std::strcmp(argv[i], flag) != 0) return nullptr;
      if (i + 1 >= argc) return nullptr;
      return argv[++i];
    };
    if (const char* v = value("--run")) run = v;
    else if (const char* v = value("--time")) time_list = v;
    else if (const char* v = value("--export")) export_path = v;
    else if (const char* v = value("--profile")) profile = v;
    else if (const char* v = value("--make-run")) make_run = v;
    else if (const char* v = value("--config")) config = v;
    else if (const char* v = value("--cameras")) cameras = std::atoi(v);
    else if (const char* v = value("--threads")) threads = std::atoi(v);
    else if (const char* v = value("--repeats")) repeats = std::max(1, std::atoi(v));
    else return BenchFail(std::string("unknown or incomplete argument '") + argv[i] +
                     "'; usage: --run DIR (--time plan400,train16 | --export FILE) [--repeats N] [--threads N], "
                     "or --make-run DIR --config FILE [--cameras V]");
  }
  if (!make_run.empty()) {
    if (config.empty() || cameras < 1 || cameras > 16)
      return BenchFail("--make-run needs --config FILE (a train config's [model]) and --cameras 1 to 16");
    try {
      ConfigReader cfg = ConfigReader::FromFile(config);
      VideoPredictorOptions m(cameras, kStoredImageHeight, kStoredImageWidth);
      ReadFields(cfg, m);  // [model] only; the file's other tables are not read
      torch::manual_seed(0);
      VideoPredictor net(m);
      PredictorRunInfo info;
      for (int v = 0; v < cameras; ++v) info.camera_names.push_back("camera" + std::to_string(v));
      info.action_low = {-1, -1, -1, -1};
      info.action_high = {1, 1, 1, 1};
      info.stats.action_std = {1, 1, 1, 1};
      info.stats.state_std = {1, 1, 1, 1, 1};
      std::filesystem::create_directories(make_run);
      LearnedPredictor::Save(make_run, net, info);
    } catch (const std::exception& e) {
      return BenchFail(e.what());
    }
    std::printf("wrote %s (%s, %d camera(s), random weights)\n", make_run.c_str(), config.c_str(), cameras);
    return 0;
  }
  if (run.empty() || (time_list.empty() == export_path.empty()))
    return BenchFail("needs --run DIR and one of --time LIST or --export FILE");

  ProcessOptions p;
  p.num_threads = threads;
  p.log_level = "warn";
  SetUpProcess(p);
  auto loaded = LearnedPredictor::Load(run, torch::kCPU);
  VideoPredictor net = loaded->net();
  const int64_t H = net->options.height(), W = net->options.width(), V = net->options.num_cameras();
  // the planner's network holds its convolution weights channels-last (as
  // LearnedPredictor loads it), the trainer's the same weights in their plain layout
  auto layout = [&](torch::MemoryFormat f) {
    torch::NoGradGuard g;
    for (auto& p : net->parameters())
      if (p.dim() == 4) p.set_data(p.contiguous(f));
  };
  auto plain_layout = [&] { layout(torch::MemoryFormat::Contiguous); };

  if (!export_path.empty()) {
    c10::Dict<std::string, at::Tensor> d;
    {  // planning: 8 samples, K = 1
      layout(torch::MemoryFormat::ChannelsLast);
      torch::NoGradGuard g;
      net->eval();
      auto in = Input(net, 8 * V, 1, false, 1);
      in.keep_frames = true;  // checked too
      auto out = net->forward(in);
      d.insert("plan.context", in.context), d.insert("plan.state", in.state), d.insert("plan.actions", in.actions);
      d.insert("plan.distributions", in.distributions);
      d.insert("plan.out.frames", out.frames), d.insert("plan.out.distributions", out.distributions);
      d.insert("plan.out.states", out.states);
    }
    {  // training: 4 trajectories, K = 2; the loss and every gradient
      plain_layout();
      net->train();
      auto in = Input(net, 4 * V, 2, true, 2);
      auto goals = Goals(4 * V, 2, H, W, 3);
      auto out = net->forward(in);
      auto loss = Loss(in, out, goals);
      net->zero_grad();
      loss.backward();
      d.insert("train.context", in.context), d.insert("train.state", in.state), d.insert("train.actions", in.actions);
      d.insert("train.distributions", in.distributions), d.insert("train.targets", in.targets);
      d.insert("train.target_states", in.target_states), d.insert("train.goals", goals);
      d.insert("train.out.loss", loss.detach());
      for (const auto& item : net->named_parameters())
        if (item.value().grad().defined()) d.insert("train.grad." + item.key(), item.value().grad());
    }
    const std::vector<char> bytes = torch::pickle_save(c10::IValue(d));
    std::ofstream file(export_path, std::ios::binary);
    file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!file.flush()) return BenchFail("writing " + export_path + " failed: " + std::strerror(errno));
    std::printf("wrote %s\n", export_path.c_str());
    return 0;
  }

  std::printf("macs %.0f\n", net->MacsPerFrame());
  for (size_t start = 0; start < time_list.size();) {
    size_t end = time_list.find(',', start);
    if (end == std::string::npos) end = time_list.size();
    const std::string w = time_list.substr(start, end - start);
    start = end + 1;
    const bool plan = w.rfind("plan", 0) == 0, train = w.rfind("train", 0) == 0, gemm = w.rfind("gemm", 0) == 0;
    const int64_t n = std::atoll(w.c_str() + (train ? 5 : 4)), seqs = n * V;
    if ((!plan && !train && !gemm) || n <= 0)
      return BenchFail("--time: '" + w + "' is not plan<samples>, train<batch> or gemm<n>");
    double best = 1e30;
    if (gemm) {  // the machine's ceiling: one float32 n x n x n matrix multiply
      auto a = torch::rand({n, n}), b = torch::rand({n, n});
      torch::mm(a, b);
      for (int r = 0; r < repeats; ++r) {
        auto t = Clock::now();
        torch::mm(a, b);
        best = std::min(best, Since(t));
      }
    } else if (plan) {
      layout(torch::MemoryFormat::ChannelsLast);
      torch::NoGradGuard g;
      net->eval();
      auto in = Input(net, seqs, 1, false, 1);
      net->forward(in);  // warm-up
      for (int r = 0; r < repeats; ++r) {
        auto t = Clock::now();
        net->forward(in);
        best = std::min(best, Since(t));
      }
    } else {
      plain_layout();
      net->train();
      torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(3e-4));
      auto in = Input(net, seqs, 2, true, 2);
      auto goals = Goals(seqs, 2, H, W, 3);
      auto step = [&] {
        auto loss = Loss(in, net->forward(in), goals);
        adam.zero_grad();
        loss.backward();
        adam.step();
      };
      step();  // warm-up
      for (int r = 0; r < repeats; ++r) {
        auto t = Clock::now();
        step();
        best = std::min(best, Since(t));
      }
    }
    if (!profile.empty() && !gemm) {  // one more call, as a Chrome trace (chrome://tracing, ui.perfetto.dev)
      torch::autograd::profiler::RecordProfile guard(profile + "." + w + ".json");
      if (plan) {
        torch::NoGradGuard g;
        net->forward(Input(net, seqs, 1, false, 1));
      } else {
        auto in = Input(net, seqs, 2, true, 2);
        auto loss = Loss(in, net->forward(in), Goals(seqs, 2, H, W, 3));
        loss.backward();
      }
    }
    std::printf("%s %.6f\n", w.c_str(), best);
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

// A run folder that does not load, a bad --time entry, an unwritable --export:
// the message and exit status 2, not std::terminate.
int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (const std::exception& e) {
    return BenchFail(e.what());
  }
}
