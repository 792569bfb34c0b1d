#include "vmpc/core/fs.h"

#include <filesystem>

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

}  // namespace
}  // namespace vmpc
