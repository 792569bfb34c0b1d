#include "vmpc/core/log.h"

#include <gtest/gtest.h>

#include "vmpc/core/error.h"

namespace vmpc {
namespace {

TEST(Log, SameComponentSameLogger) { EXPECT_EQ(Logger("test_a").get(), Logger("test_a").get()); }

TEST(Log, LevelAppliesToExistingAndNewLoggers) {
  auto before = Logger("test_b");
  SetLogLevel("error");
  EXPECT_EQ(before->level(), spdlog::level::err);
  EXPECT_EQ(Logger("test_c")->level(), spdlog::level::err);
  SetLogLevel("info");
  EXPECT_EQ(before->level(), spdlog::level::info);
}

TEST(Log, BadLevelNamesValidValues) {
  try {
    SetLogLevel("verbose");
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "--log-level 'verbose' is not a level; valid values are: trace, debug, info, warn, error, off");
  }
}

}  // namespace
}  // namespace vmpc
