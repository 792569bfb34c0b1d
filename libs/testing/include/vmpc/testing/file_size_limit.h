#pragma once
/// A full disk, made in a test: `body` runs in this process with its files
/// unable to grow beyond `bytes` (the soft RLIMIT_FSIZE, with SIGXFSZ ignored,
/// so a write past it fails with EFBIG as a write to a full disk fails with
/// ENOSPC); the limit and the signal's handler are restored afterwards. In
/// this process, not a forked child: a child forked after the simulator's
/// renderer started its threads would wait for them forever.
///
///   EXPECT_EQ(vmpc::testing::WithFileSizeLimit(4096, [&] { ...; return 0; }), 0);
#include <cstdint>
#include <functional>

namespace vmpc::testing {

/// Returns `body`'s return value, 7 if it threw, -1 if the limit could not
/// be set.
int WithFileSizeLimit(std::uint64_t bytes, const std::function<int()>& body);

}  // namespace vmpc::testing
