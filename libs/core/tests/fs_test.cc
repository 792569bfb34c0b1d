#include "vmpc/core/fs.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "vmpc/core/error.h"
#include "vmpc/testing/temp_dir.h"

namespace vmpc {
namespace {
namespace fs = std::filesystem;

TEST(AtomicFile, UncommittedLeavesNothing) {
  testing::TempDir dir;
  const std::string target = dir.path() + "/out.txt";
  {
    AtomicFile f(target);
    std::FILE* fp = std::fopen(f.temp_path().c_str(), "w");
    std::fputs("half", fp);
    std::fclose(fp);
    EXPECT_TRUE(IsPartialName(fs::path(f.temp_path()).filename().string()));
  }
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(AtomicFile, TextRoundTrip) {
  testing::TempDir dir;
  WriteTextFile(dir.path() + "/a.txt", "hello\n");
  EXPECT_EQ(ReadTextFile(dir.path() + "/a.txt"), "hello\n");
  WriteTextFile(dir.path() + "/a.txt", "again");
  EXPECT_EQ(ReadTextFile(dir.path() + "/a.txt"), "again");
}

TEST(AtomicFile, MissingFileNamesPath) {
  try {
    ReadTextFile("/nonexistent/x.toml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "cannot read /nonexistent/x.toml: no such file");
  }
}

// Two runs never write into one directory: the second is refused with the
// first's pid; shards (shared locks) may share it with each other only.
TEST(DirLock, SecondWriterIsRefusedUntilTheFirstEnds) {
  testing::TempDir dir;
  const std::string out = dir.path() + "/run";
  const std::string refused = out + " is in use by another vmpc run (pid " + std::to_string(getpid()) +
                              "); collect needs it to itself: wait for that run to end or choose another output "
                              "directory";
  {
    const DirLock first(out, "train-predictor");
    try {
      const DirLock second(out, "collect");
      FAIL();
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()), refused);
    }
    EXPECT_THROW(DirLock(out, "collect", DirLock::Mode::kShared), Error);
  }
  {
    const DirLock shard0(out, "collect", DirLock::Mode::kShared);
    const DirLock shard1(out, "collect", DirLock::Mode::kShared);
    EXPECT_THROW(DirLock(out, "collect"), Error);
  }
  EXPECT_NO_THROW(DirLock(out, "collect"));
}

// A temporary whose process is gone (a kill, a full disk) is removed; one of
// a live process is kept.
TEST(RemoveStalePartials, OnlyThoseOfDeadProcesses) {
  testing::TempDir dir;
  const std::string dead = dir.path() + "/.checkpoint.pt.partial-2147483646";
  const std::string live = dir.path() + "/.checkpoint.pt.partial-" + std::to_string(getpid());
  const std::string other = dir.path() + "/checkpoint.pt";
  for (const auto& p : {dead, live, other}) std::ofstream(p) << "x";
  RemoveStalePartials(dir.path());
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
}

}  // namespace
}  // namespace vmpc
