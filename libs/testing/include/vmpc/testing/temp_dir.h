#pragma once
/// A fresh directory under $TMPDIR for one test, removed afterwards.
#include <string>

namespace vmpc::testing {

class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// The repository root (tests run with VMPC_SOURCE_DIR set by CMake).
std::string SourceDir();

}  // namespace vmpc::testing
