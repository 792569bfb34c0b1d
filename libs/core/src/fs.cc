#include "vmpc/core/fs.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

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
  const int synced = ::fsync(fd), err = errno;
  ::close(fd);
  VMPC_CHECK(synced == 0, "writing ", path_, " failed: ", std::strerror(err));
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
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  // a FIFO or a device would block or never end: only regular files are read
  VMPC_CHECK(!fs::exists(st) || fs::is_regular_file(st), "cannot read ", path, ": ",
             fs::is_directory(st) ? "a directory, not a file" : "not a regular file (a FIFO, socket or device)");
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

DirLock::DirLock(const std::string& dir, const std::string& what, Mode mode)
    : dir_(dir), uncaught_(std::uncaught_exceptions()) {
  if (mode == Mode::kExclusive) {
    std::error_code ec;
    for (fs::path p = fs::absolute(dir, ec).lexically_normal(); !p.empty() && !fs::exists(p, ec);
         p = p.parent_path()) {
      created_ = p.string();
      if (p == p.parent_path()) break;
    }
  }
  MakeDirs(dir);
  const std::string path = (fs::path(dir) / ".vmpc.lock").string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  VMPC_CHECK(fd_ >= 0, "cannot open the lock file ", path, ": ", std::strerror(errno));
  if (::flock(fd_, (mode == Mode::kExclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) != 0) {
    const int err = errno;
    char holder[32] = {};
    const ssize_t n = ::pread(fd_, holder, sizeof(holder) - 1, 0);
    ::close(fd_);
    fd_ = -1;
    VMPC_CHECK(err == EWOULDBLOCK, "cannot lock ", path, ": ", std::strerror(err));
    std::string pid(holder, n > 0 ? static_cast<std::size_t>(n) : 0);
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    // the last exclusive holder's pid; a shared holder (a shard) writes none, so a dead one is not named
    if (!pid.empty() && ::kill(std::atoi(pid.c_str()), 0) != 0 && errno == ESRCH) pid.clear();
    Fail(dir, " is in use by another vmpc run", pid.empty() ? "" : " (pid " + pid + ")", "; ", what,
         " needs it to itself: wait for that run to end or choose another output directory");
  }
  if (mode == Mode::kExclusive) {
    // the pid only names this run in the message of one that is refused: a failed write is harmless
    const std::string pid = std::to_string(getpid()) + "\n";
    if (::ftruncate(fd_, 0) == 0) (void)!::pwrite(fd_, pid.data(), pid.size(), 0);
  }
}

DirLock::~DirLock() {
  if (fd_ >= 0 && !created_.empty() && std::uncaught_exceptions() > uncaught_) RemoveIfRefused();
  if (fd_ >= 0) ::close(fd_);
}

void DirLock::RemoveIfRefused() noexcept {
  std::error_code ec;
  std::vector<fs::path> written;
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    const std::string name = e.path().filename().string();
    if (name != ".vmpc.lock" && name != "config.toml") return;  // the run wrote something: keep it all
    written.push_back(e.path());
  }
  if (ec) return;
  for (const auto& p : written) fs::remove(p, ec);
  // the directories this lock created, innermost first; fs::remove leaves a non-empty one
  const fs::path top = fs::path(created_);
  for (fs::path p = fs::absolute(dir_, ec).lexically_normal(); !p.empty(); p = p.parent_path()) {
    if (!fs::remove(p, ec) || p == top || p == p.parent_path()) break;
  }
}

void RemoveStalePartials(const std::string& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!IsPartialName(name)) continue;
    const int pid = std::atoi(name.c_str() + name.rfind('-') + 1);
    if (pid > 0 && (::kill(pid, 0) == 0 || errno == EPERM)) continue;
    std::error_code rm;
    fs::remove(e.path(), rm);
  }
}

}  // namespace vmpc
