#include "vmpc/distributed/process_group.h"

#include <torch/csrc/distributed/c10d/FileStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#include <torch/torch.h>

#include <chrono>
#include <cstdlib>

#include "vmpc/core/error.h"
#include "vmpc/core/log.h"

namespace vmpc::distributed {
namespace {

using Clock = std::chrono::steady_clock;

int EnvInt(const char* name, int fallback, int lo, int hi) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  VMPC_CHECK(end && *end == '\0', "environment variable ", name, "='", v, "' is not an integer");
  VMPC_CHECK(x >= lo && x <= hi, "environment variable ", name, "=", x, " is out of range [", lo, ", ", hi, "]");
  return static_cast<int>(x);
}

/// c10d's message without its C++ backtrace.
std::string Message(const std::exception& e) {
  if (const auto* c = dynamic_cast<const c10::Error*>(&e)) return c->what_without_backtrace();
  return e.what();
}

}  // namespace

DistributedOptions FromEnvironment(DistributedOptions o) {
  o.world_size = EnvInt("WORLD_SIZE", o.world_size, 1, 1 << 16);
  o.rank = EnvInt("RANK", o.rank, 0, o.world_size - 1);
  o.local_rank = EnvInt("LOCAL_RANK", o.local_rank, 0, 1 << 16);
  if (const char* a = std::getenv("MASTER_ADDR"); a && *a) o.master_addr = a;
  o.master_port = EnvInt("MASTER_PORT", o.master_port, 1, 65535);
  return o;
}

struct ProcessGroup::State {
  DistributedOptions options;
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> pg;
  double comm_seconds = 0;

  /// Runs a collective; c10d's timeouts and transport errors become one message.
  template <typename F>
  void Collective(const char* what, F&& f) {
    const auto t0 = Clock::now();
    try {
      f();
    } catch (const std::exception& e) {
      Fail("distributed: rank ", options.rank, " of ", options.world_size, ": ", what, " failed: another rank died, "
           "stopped or is not running (timeout ", options.timeout_s, " s; distributed.timeout_s). c10d said: ",
           Message(e));
    }
    comm_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  }
};

ProcessGroup::ProcessGroup(std::unique_ptr<State> s) : state_(std::move(s)) {}
ProcessGroup::~ProcessGroup() = default;
int ProcessGroup::rank() const { return state_->options.rank; }
int ProcessGroup::world_size() const { return state_->options.world_size; }
double ProcessGroup::communication_seconds() const { return state_->comm_seconds; }

std::unique_ptr<ProcessGroup> ProcessGroup::Create(const DistributedOptions& o) {
  VMPC_CHECK(o.world_size >= 1 && o.rank >= 0 && o.rank < o.world_size, "distributed: rank ", o.rank,
             " is not in [0, WORLD_SIZE=", o.world_size, ")");
  VMPC_CHECK(o.timeout_s > 0, "distributed.timeout_s must be > 0, got ", o.timeout_s);
  VMPC_CHECK(o.bucket_mb > 0, "distributed.bucket_mb must be > 0, got ", o.bucket_mb);
  auto s = std::make_unique<State>();
  s->options = o;
  const auto timeout = std::chrono::milliseconds(static_cast<int64_t>(o.timeout_s * 1000));
  const std::string where = o.file_store.empty()
                                ? StrCat("MASTER_ADDR=", o.master_addr, " MASTER_PORT=", o.master_port)
                                : StrCat("file store ", o.file_store);
  try {
    if (o.file_store.empty()) {
      c10d::TCPStoreOptions so;
      so.port = static_cast<std::uint16_t>(o.master_port);
      so.isServer = o.rank == 0;
      so.numWorkers = o.world_size;
      so.timeout = timeout;
      s->store = c10::make_intrusive<c10d::TCPStore>(o.master_addr, so);
    } else {
      auto fs = c10::make_intrusive<c10d::FileStore>(o.file_store, o.world_size);
      fs->setTimeout(timeout);
      s->store = fs;
    }
    auto go = c10d::ProcessGroupGloo::Options::create(timeout);
    go->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(
        o.file_store.empty() ? o.master_addr : std::string("127.0.0.1")));
    s->pg = c10::make_intrusive<c10d::ProcessGroupGloo>(s->store, o.rank, o.world_size, go);
  } catch (const std::exception& e) {
    Fail("distributed: rank ", o.rank, " of ", o.world_size, " could not join the group at ", where, " within ",
         o.timeout_s, " s (distributed.timeout_s): are all ", o.world_size,
         " ranks started, with the same address? c10d said: ", Message(e));
  }
  Logger("distributed")->info("rank {} of {} joined ({}, Gloo)", o.rank, o.world_size, where);
  return std::unique_ptr<ProcessGroup>(new ProcessGroup(std::move(s)));
}

void ProcessGroup::BroadcastParameters(torch::nn::Module& module) {
  torch::NoGradGuard g;
  std::vector<at::Tensor> tensors;
  for (auto& p : module.parameters()) tensors.push_back(p);
  for (auto& b : module.buffers()) tensors.push_back(b);
  if (tensors.empty()) return;
  // one flat buffer per dtype would be more general; every tensor here is float32
  std::vector<at::Tensor> flat{torch::cat([&] {
    std::vector<at::Tensor> v;
    for (auto& t : tensors) v.push_back(t.detach().reshape(-1).to(torch::kFloat32));
    return v;
  }())};
  state_->Collective("broadcasting the parameters", [&] { state_->pg->broadcast(flat)->wait(); });
  int64_t offset = 0;
  for (auto& t : tensors) {
    const int64_t n = t.numel();
    t.copy_(flat[0].narrow(0, offset, n).view_as(t));
    offset += n;
  }
}

void ProcessGroup::AllReduceGradients(torch::nn::Module& module) {
  torch::NoGradGuard g;
  std::vector<at::Tensor> params;
  for (auto& p : module.parameters())
    if (p.requires_grad()) params.push_back(p);
  const double scale = 1.0 / state_->options.world_size;
  const std::size_t cap = std::max<std::size_t>(state_->options.bucket_bytes() / sizeof(float), 1);
  size_t i = 0;
  while (i < params.size()) {
    // a bucket: consecutive gradients up to the size cap
    std::vector<at::Tensor> parts;
    std::size_t n = 0;
    const size_t first = i;
    for (; i < params.size() && (parts.empty() || n + params[i].numel() <= cap); ++i) {
      at::Tensor grad = params[i].grad();
      if (!grad.defined()) grad = torch::zeros_like(params[i]);
      parts.push_back(grad.reshape(-1));
      n += params[i].numel();
    }
    std::vector<at::Tensor> flat{torch::cat(parts)};
    state_->Collective("all-reducing the gradients", [&] { state_->pg->allreduce(flat)->wait(); });
    flat[0].mul_(scale);
    int64_t offset = 0;
    for (size_t j = first; j < i; ++j) {
      auto& p = params[j];
      const int64_t k = p.numel();
      if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
      p.mutable_grad().copy_(flat[0].narrow(0, offset, k).view_as(p));
      offset += k;
    }
  }
}

bool ProcessGroup::AnyTrue(bool flag) {
  std::vector<at::Tensor> t{torch::full({1}, flag ? 1.0f : 0.0f)};
  state_->Collective("agreeing on stopping", [&] { state_->pg->allreduce(t)->wait(); });
  return t[0].item<float>() > 0;
}

void ProcessGroup::Barrier() {
  state_->Collective("waiting at a barrier", [&] { state_->pg->barrier()->wait(); });
}

}  // namespace vmpc::distributed
