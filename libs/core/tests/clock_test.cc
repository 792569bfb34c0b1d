#include "vmpc/core/clock.h"

#include <gtest/gtest.h>

#include <thread>

namespace vmpc {
namespace {

TEST(Clock, SecondsSinceCountsTheTimeFromItsStart) {
  const auto start = SteadyClock::now();
  EXPECT_GE(SecondsSince(start), 0.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const double later = SecondsSince(start);
  EXPECT_GE(later, 0.02);
  EXPECT_LT(SecondsSince(SteadyClock::now()), later);  // a later start, a shorter interval
}

}  // namespace
}  // namespace vmpc
