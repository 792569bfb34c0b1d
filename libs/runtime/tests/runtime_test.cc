#include "vmpc/runtime/runtime.h"

#include <ATen/Parallel.h>
#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/core/process.h"

namespace vmpc {
namespace {

TEST(Runtime, UsesConfiguredThreads) {
  ProcessOptions opts;
  opts.num_threads = 1;
  EXPECT_EQ(SetUpProcess(opts), 1);
  EXPECT_EQ(at::get_num_threads(), 1);
  opts.num_threads = 0;
  EXPECT_EQ(SetUpProcess(opts), CoreCount());
  EXPECT_EQ(at::get_num_threads(), CoreCount());
  opts.num_threads = 1;  // as the test main left it
  SetUpProcess(opts);
}

TEST(Runtime, NegativeThreadsIsAnError) {
  ProcessOptions opts;
  opts.num_threads = -2;
  EXPECT_THROW(SetUpProcess(opts), Error);
  opts.num_threads = 100000;  // once spawned ~1,000 threads
  try {
    SetUpProcess(opts);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "threads must be in [0, 256] (0 = one per core), got 100000");
  }
}

}  // namespace
}  // namespace vmpc
