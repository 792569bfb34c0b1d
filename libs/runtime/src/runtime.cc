#include "vmpc/runtime/runtime.h"

#include <ATen/Parallel.h>

#include "vmpc/core/error.h"
#include "vmpc/core/log.h"
#include "vmpc/core/process.h"

namespace vmpc {

int SetUpProcess(const ProcessOptions& options) {
  SetLogLevel(options.log_level);
  VMPC_CHECK(options.num_threads >= 0 && options.num_threads <= 256, "threads must be in [0, 256] (0 = one per core), got ",
             options.num_threads);
  if (options.tune_allocator) KeepFreedMemory();
  const int threads = options.num_threads > 0 ? options.num_threads : CoreCount();
  at::set_num_threads(threads);
  Logger("runtime")->debug("intra-op threads: {}", threads);
  return threads;
}

}  // namespace vmpc
