#include "vmpc/core/fs.h"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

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

// A FIFO would block the read for ever (no writer) and a directory has no
// text: both are refused by name instead.
TEST(AtomicFile, OnlyRegularFilesAreRead) {
  testing::TempDir dir;
  const std::string fifo = dir.path() + "/config.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  try {
    ReadTextFile(fifo);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot read " + fifo + ": not a regular file (a FIFO, socket or device)");
  }
  try {
    ReadTextFile(dir.path());
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot read " + dir.path() + ": a directory, not a file");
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

// A run refused while it holds the lock (an exception) leaves no --out behind:
// the directories the lock created go, with the lock and the effective config;
// a directory that was there, or that holds anything else, stays whole.
TEST(DirLock, ARefusedRunRemovesWhatItCreated) {
  testing::TempDir dir;
  const auto refused = [](const std::string& out, const std::vector<std::string>& files) {
    try {
      const DirLock lock(out, "deploy");
      for (const auto& f : files) std::ofstream(out + "/" + f) << "x";
      Fail("refused");
    } catch (const Error&) {
    }
  };
  refused(dir.path() + "/new/a/b", {"config.toml"});
  EXPECT_FALSE(fs::exists(dir.path() + "/new"));
  EXPECT_TRUE(fs::exists(dir.path()));
  fs::create_directories(dir.path() + "/there");
  refused(dir.path() + "/there/run", {});
  EXPECT_FALSE(fs::exists(dir.path() + "/there/run"));
  EXPECT_TRUE(fs::exists(dir.path() + "/there"));
  refused(dir.path() + "/there", {"config.toml"});
  EXPECT_TRUE(fs::exists(dir.path() + "/there/config.toml"));  // not this lock's to remove
  refused(dir.path() + "/worked", {"config.toml", "metrics.csv"});
  EXPECT_TRUE(fs::exists(dir.path() + "/worked/metrics.csv"));
  EXPECT_TRUE(fs::exists(dir.path() + "/worked/config.toml"));
  { const DirLock ok(dir.path() + "/ended", "deploy"); }
  EXPECT_TRUE(fs::exists(dir.path() + "/ended"));  // a run that ended keeps its folder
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
