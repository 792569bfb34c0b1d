// A tiny training program for the distributed tests: a conv + linear model
// trained with plain SGD on deterministic data.  Chunk c of step s is drawn
// from a seed of (s, c).
//
//   RANK=r WORLD_SIZE=2 distributed_worker ddp OUT [FILE_STORE [TIMEOUT_S]]
//                                          rank r trains on chunk r, gradients all-reduced
//   distributed_worker single OUT          one process on chunks 0 and 1 together
// Writes the final parameters to OUT as text, one number per line.
#include <torch/torch.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>

#include "vmpc/core/error.h"
#include "vmpc/distributed/process_group.h"

namespace {

torch::nn::Sequential Model() {
  return torch::nn::Sequential(torch::nn::Conv2d(torch::nn::Conv2dOptions(2, 4, 3).padding(1)), torch::nn::Tanh(),
                               torch::nn::Flatten(), torch::nn::Linear(4 * 8 * 8, 3));
}

std::pair<torch::Tensor, torch::Tensor> Chunk(int step, int c) {
  auto gen = at::detail::createCPUGenerator(static_cast<uint64_t>(1000 * step + c));
  return {torch::randn({4, 2, 8, 8}, gen), torch::randn({4, 3}, gen)};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: distributed_worker ddp|single OUT [FILE_STORE [TIMEOUT_S]]\n";
    return 2;
  }
  torch::set_num_threads(1);
  const bool ddp = std::strcmp(argv[1], "ddp") == 0;
  try {
    std::unique_ptr<vmpc::distributed::ProcessGroup> pg;
    int rank = 0;
    if (ddp) {
      vmpc::distributed::DistributedOptions o = vmpc::distributed::FromEnvironment();
      if (argc > 3) o.file_store = argv[3];
      if (argc > 4) o.timeout_s = std::atof(argv[4]);
      o.bucket_mb = 512.0 / (1 << 20);  // several buckets even for this tiny model
      pg = vmpc::distributed::ProcessGroup::Create(o);
      rank = pg->rank();
    }
    torch::manual_seed(100 + rank);  // different on every rank: the broadcast must make them equal
    auto model = Model();
    if (pg) pg->BroadcastParameters(*model);
    torch::optim::SGD sgd(model->parameters(), 0.1);
    for (int step = 0; step < 5; ++step) {
      torch::Tensor x, y;
      if (ddp) {
        std::tie(x, y) = Chunk(step, rank);
      } else {
        auto [x0, y0] = Chunk(step, 0);
        auto [x1, y1] = Chunk(step, 1);
        x = torch::cat({x0, x1});
        y = torch::cat({y0, y1});
      }
      auto loss = torch::mse_loss(model->forward(x), y);
      sgd.zero_grad();
      loss.backward();
      if (pg) pg->AllReduceGradients(*model);
      sgd.step();
    }
    std::ofstream out(argv[2]);
    out.precision(9);
    for (const auto& p : model->parameters()) {
      auto flat = p.detach().reshape(-1).contiguous();
      for (int64_t i = 0; i < flat.numel(); ++i) out << flat[i].item<float>() << "\n";
    }
  } catch (const vmpc::Error& e) {
    std::cerr << "distributed_worker: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
