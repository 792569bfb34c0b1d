#pragma once
// Wall-clock intervals for progress lines and timings: the steady clock, in seconds.
#include <chrono>

namespace vmpc {

using SteadyClock = std::chrono::steady_clock;

/// Seconds from `start` to now on the steady clock.
inline double SecondsSince(SteadyClock::time_point start) {
  return std::chrono::duration<double>(SteadyClock::now() - start).count();
}

}  // namespace vmpc
