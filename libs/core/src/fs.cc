#include "vmpc/core/fs.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "vmpc/core/error.h"

namespace vmpc {
namespace fs = std::filesystem;

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  const fs::path p(path_);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  temp_path_ = (dir / ("." + p.filename().string() + ".partial-" + std::to_string(getpid()))).string();
}

AtomicFile::~AtomicFile() {
  if (!committed_) std::remove(temp_path_.c_str());
}

void AtomicFile::Commit() {
  VMPC_CHECK(!committed_, "AtomicFile::Commit called twice for ", path_);
  const int fd = ::open(temp_path_.c_str(), O_RDONLY);
  VMPC_CHECK(fd >= 0, "cannot open ", temp_path_, " to commit it as ", path_, ": ", std::strerror(errno));
  ::fsync(fd);
  ::close(fd);
  VMPC_CHECK(std::rename(temp_path_.c_str(), path_.c_str()) == 0, "cannot rename ", temp_path_, " to ",
             path_, ": ", std::strerror(errno));
  committed_ = true;
}

bool IsPartialName(const std::string& file_name) {
  return !file_name.empty() && file_name[0] == '.' && file_name.find(".partial-") != std::string::npos;
}

void WriteTextFile(const std::string& path, const std::string& text) {
  AtomicFile file(path);
  {
    std::ofstream out(file.temp_path(), std::ios::binary);
    VMPC_CHECK(out.good(), "cannot write ", path, ": ", std::strerror(errno));
    out << text;
    out.flush();
    VMPC_CHECK(out.good(), "writing ", path, " failed: ", std::strerror(errno));
  }
  file.Commit();
}

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  VMPC_CHECK(in.good(), "cannot read ", path, ": ", fs::exists(path) ? std::strerror(errno) : "no such file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void MakeDirs(const std::string& path) {
  std::error_code ec;
  fs::create_directories(path, ec);
  VMPC_CHECK(!ec, "cannot create directory ", path, ": ", ec.message());
}

}  // namespace vmpc
