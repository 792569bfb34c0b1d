#pragma once
/// Process set-up shared by every `vmpc` subcommand: threads, allocator,
/// MuJoCo error handlers.  Call once at the start of main().
///
///   vmpc::ProcessOptions opts;
///   opts.num_threads = 0;          // 0 = one per core
///   vmpc::SetUpProcess(opts);
#include <string>
#include <vector>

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
int SetUpProcess(const ProcessOptions& options);

/// Installs MuJoCo error/warning handlers: errors throw vmpc::Error instead of
/// printing "Press Enter to exit" and calling exit(1); warnings are logged.
/// Idempotent; SetUpProcess calls it.
void InstallMujocoHandlers();

/// The number of cores this process may use.
int CoreCount();

/// Runs a program with an argument vector, never through a shell (arguments
/// are passed as they are, quotes and `$(…)` included), and waits for it.
/// Returns its exit status, or 128 + the signal that ended it.
/// @throws vmpc::Error naming argv[0] if it cannot be started.
int RunProgram(const std::vector<std::string>& argv);

/// The directory of the running executable ("" if /proc is unavailable).
std::string ExecutableDir();

}  // namespace vmpc
