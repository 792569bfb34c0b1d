// GoogleTest main for vmpc's test binaries: quiet logs, one intra-op thread.
// ctest runs one test per core (`-j $(nproc)`): a test process with a
// thread per core besides it oversubscribes the machine, and
// OpenMP's spinning workers then slow LibTorch's training tests ~10x (the CI
// run of 2026-12-17 timed out PredictorTrainer.ShortRunBeatsCopyLast at 600 s).
#include <gtest/gtest.h>

#include "vmpc/core/log.h"
#include "vmpc/runtime/runtime.h"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  vmpc::ProcessOptions opts;
  opts.log_level = "warn";
  opts.num_threads = 1;
  vmpc::SetUpProcess(opts);
  return RUN_ALL_TESTS();
}
