#pragma once
/// Process set-up shared by every `vmpc` program (the CLI, the benches, the
/// test binaries): log level, allocator, LibTorch's intra-op threads.  Call
/// once at the start of main().  (MuJoCo's error handlers are libs/sim's:
/// vmpc/sim/mujoco_errors.h, installed by the simulator itself.)
///
///   vmpc::ProcessOptions opts;
///   opts.num_threads = 0;          // 0 = one per core
///   vmpc::SetUpProcess(opts);
#include <string>

namespace vmpc {

struct ProcessOptions {
  /// LibTorch intra-op threads; 0 = the number of cores.
  int num_threads = 0;
  /// Log level: trace, debug, info, warn, error, off.
  std::string log_level = "info";
  /// Keep freed memory in the process instead of returning it to the kernel on
  /// every large free: batch-200 inference otherwise page-faults on each op
  /// and runs several times slower (PLATFORM.md, glibc's mmap threshold).
  bool tune_allocator = true;
};

/// Applies the options; returns the number of intra-op threads in use.
/// @throws vmpc::Error on a thread count outside [0, 256].
int SetUpProcess(const ProcessOptions& options);

}  // namespace vmpc
