#pragma once
/// A full disk, made in a test: `body` runs in a child process whose files may
/// not grow beyond `bytes` (RLIMIT_FSIZE with SIGXFSZ ignored, so a write past
/// it fails with EFBIG as a write to a full disk fails with ENOSPC).
///
///   EXPECT_EQ(vmpc::testing::WithFileSizeLimit(4096, [&] { ...; return 0; }), 0);
#include <cstdint>
#include <functional>

namespace vmpc::testing {

/// Returns `body`'s return value as the child's exit status, or 128 + the
/// signal that killed the child (a crash shows as 139).
int WithFileSizeLimit(std::uint64_t bytes, const std::function<int()>& body);

}  // namespace vmpc::testing
