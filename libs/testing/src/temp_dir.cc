#include "vmpc/testing/temp_dir.h"

#include <cstdlib>
#include <filesystem>

#include "vmpc/core/error.h"

namespace vmpc::testing {

TempDir::TempDir() {
  const char* base = std::getenv("TMPDIR");
  std::string pattern = std::string(base && *base ? base : "/tmp") + "/vmpc_test_XXXXXX";
  VMPC_CHECK(mkdtemp(pattern.data()) != nullptr, "cannot create a temporary directory from ", pattern);
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string SourceDir() {
  const char* dir = std::getenv("VMPC_SOURCE_DIR");
  return dir ? dir : ".";
}

}  // namespace vmpc::testing
