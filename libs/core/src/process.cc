#include "vmpc/core/process.h"

#include <malloc.h>
#include <sched.h>

#include <thread>

#include <ATen/Parallel.h>
#include <mujoco/mujoco.h>

#include "vmpc/core/error.h"
#include "vmpc/core/log.h"

namespace vmpc {
namespace {

void MujocoError(const char* message) { Fail("MuJoCo error: ", message); }

void MujocoWarning(const char* message) { Logger("mujoco")->warn("{}", message); }

}  // namespace

int CoreCount() {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
  const unsigned n = std::thread::hardware_concurrency();
  return n > 0 ? static_cast<int>(n) : 1;
}

void InstallMujocoHandlers() {
  mju_user_error = MujocoError;
  mju_user_warning = MujocoWarning;
}

int SetUpProcess(const ProcessOptions& options) {
  SetLogLevel(options.log_level);
  VMPC_CHECK(options.num_threads >= 0, "threads must be >= 0 (0 = one per core), got ",
             options.num_threads);
  if (options.tune_allocator) {
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_TOP_PAD, 256 << 20);
  }
  const int threads = options.num_threads > 0 ? options.num_threads : CoreCount();
  at::set_num_threads(threads);
  InstallMujocoHandlers();
  Logger("core")->debug("intra-op threads: {}", threads);
  return threads;
}

}  // namespace vmpc
