#include "vmpc/testing/file_size_limit.h"

#include <sys/resource.h>

#include <csignal>
#include <exception>

namespace vmpc::testing {
namespace {

// The soft file-size limit and SIGXFSZ's handler while it lives, restored after.
class ScopedFileSizeLimit {
 public:
  explicit ScopedFileSizeLimit(std::uint64_t bytes) {
    getrlimit(RLIMIT_FSIZE, &saved_);
    handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit lowered = saved_;
    lowered.rlim_cur = saved_.rlim_max == RLIM_INFINITY || bytes < saved_.rlim_max ? bytes : saved_.rlim_max;
    set_ = setrlimit(RLIMIT_FSIZE, &lowered) == 0;
  }
  ~ScopedFileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, handler_);
  }
  ScopedFileSizeLimit(const ScopedFileSizeLimit&) = delete;
  ScopedFileSizeLimit& operator=(const ScopedFileSizeLimit&) = delete;
  bool set() const { return set_; }

 private:
  rlimit saved_{};
  void (*handler_)(int) = SIG_DFL;
  bool set_ = false;
};

}  // namespace

int WithFileSizeLimit(std::uint64_t bytes, const std::function<int()>& body) {
  const ScopedFileSizeLimit limit(bytes);
  if (!limit.set()) return -1;
  try {
    return body();
  } catch (const std::exception&) {
    return 7;  // an exception the body did not expect
  }
}

}  // namespace vmpc::testing
