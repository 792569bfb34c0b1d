#include "vmpc/core/error.h"

#include <gtest/gtest.h>

namespace vmpc {
namespace {

TEST(Error, CheckThrowsWithConcatenatedMessage) {
  try {
    const double sigma = -0.5;
    VMPC_CHECK(sigma > 0, "explore.sigma_xy must be > 0, got ", sigma);
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "explore.sigma_xy must be > 0, got -0.5");
  }
}

TEST(Error, CheckPassesSilently) { EXPECT_NO_THROW(VMPC_CHECK(1 + 1 == 2, "never")); }

TEST(Error, StrCat) { EXPECT_EQ(StrCat("a", 1, '/', 2.5), "a1/2.5"); }

}  // namespace
}  // namespace vmpc
