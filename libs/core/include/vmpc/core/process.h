#pragma once
/// Process helpers: cores, running a program, the executable's directory,
/// the allocator.  (The set-up of a vmpc program, LibTorch's threads
/// included, is vmpc/runtime/runtime.h.)
#include <string>
#include <vector>

namespace vmpc {

/// The number of cores this process may use.
int CoreCount();

/// Runs a program with an argument vector, never through a shell (arguments
/// are passed as they are, quotes and `$(…)` included), and waits for it.
/// Returns its exit status, or 128 + the signal that ended it.
/// @throws vmpc::Error naming argv[0] if it cannot be started.
int RunProgram(const std::vector<std::string>& argv);

/// The directory of the running executable ("" if /proc is unavailable).
std::string ExecutableDir();

/// Keeps freed memory in the process instead of returning it to the kernel
/// on every large free (glibc's mmap threshold and trim): batch-200 inference
/// otherwise page-faults on each op and runs several times slower.
void KeepFreedMemory();

}  // namespace vmpc
