// Registration network speed: training steps/s (batch 16 pairs, both
// directions) for the small and the paper widths, and the latency of one
// planning-time call (2 cameras × {start, goal} = 4 pairs at 48×64).
//
//   build/bin/bench_registration [--repeats 3]
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <cstring>

#include "vmpc/registration/loss.h"
#include "vmpc/registration/registration_net.h"
#include "vmpc/runtime/runtime.h"

using namespace vmpc;
using namespace vmpc::registration;
using Clock = std::chrono::steady_clock;

static double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

int main(int argc, char** argv) {
  int repeats = 3;
  for (int i = 1; i + 1 < argc; i += 2)
    if (!std::strcmp(argv[i], "--repeats")) repeats = std::atoi(argv[i + 1]);
  ProcessOptions p;
  p.log_level = "warn";
  const int threads = SetUpProcess(p);
  std::printf("registration network on %d threads, 48x64\n\n", threads);
  std::printf("| config | MFLOP/pair | train steps/s (16 pairs, both directions) | plan-time call (4 pairs) |\n"
              "|---|---:|---:|---:|\n");
  const std::pair<const char*, RegistrationNetOptions> configs[] = {
      {"small (16/32/64, 32/16/8)", RegistrationNetOptions().down_widths({16, 32, 64}).up_widths({32, 16, 8})},
      {"paper (128/256/512, 256/128/64)", RegistrationNetOptions()},
  };
  for (const auto& [name, opts] : configs) {
    torch::manual_seed(0);
    RegistrationNet net(opts);
    torch::optim::Adam adam(net->parameters(), 1e-4);
    auto a = torch::rand({16, 3, 48, 64}), b = torch::rand({16, 3, 48, 64});
    auto step = [&] {
      auto f = net->forward(torch::cat({a, b}), torch::cat({b, a}));
      auto loss = PhotometricLoss(torch::cat({a, b}), torch::cat({b, a}), f) + 0.1 * SecondOrderSmoothness(f);
      adam.zero_grad();
      loss.backward();
      adam.step();
    };
    step();
    auto t = Clock::now();
    for (int r = 0; r < repeats; ++r) step();
    const double sps = repeats / Since(t);
    torch::NoGradGuard g;
    auto s4 = torch::rand({4, 3, 48, 64}), t4 = torch::rand({4, 3, 48, 64});
    net->forward(s4, t4);
    t = Clock::now();
    for (int r = 0; r < 10; ++r) net->forward(s4, t4);
    const double ms = 1000 * Since(t) / 10;
    std::printf("| %s | %.1f | %.2f | %.1f ms |\n", name, 2 * net->Macs(48, 64) / 1e6, sps, ms);
    std::fflush(stdout);
  }
  return 0;
}
