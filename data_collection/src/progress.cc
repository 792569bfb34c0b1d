#include "vmpc/data_collection/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "vmpc/core/log.h"

namespace vmpc::data_collection {

std::string FormatProgress(std::int64_t done, std::int64_t total, double elapsed_s, const std::string& unit) {
  const int width = 20;
  const double frac = total > 0 ? std::min(1.0, static_cast<double>(done) / total) : 1.0;
  const int filled = static_cast<int>(frac * width + 1e-9);
  std::string bar = "[" + std::string(filled, '#') + std::string(width - filled, ' ') + "]";
  const double per_min = elapsed_s > 0 ? 60.0 * done / elapsed_s : 0.0;
  char eta[32] = "--:--";
  if (done > 0 && done < total) {
    const long s = static_cast<long>((total - done) * elapsed_s / done + 0.5);
    std::snprintf(eta, sizeof(eta), "%ld:%02ld", s / 60, s % 60);
  } else if (done >= total) {
    std::snprintf(eta, sizeof(eta), "0:00");
  }
  char buf[160];
  std::snprintf(buf, sizeof(buf), "%s %lld/%lld  %.1f %s/min  ETA %s", bar.c_str(), static_cast<long long>(done),
                static_cast<long long>(total), per_min, unit.c_str(), eta);
  return buf;
}

Progress::Progress(std::string label, std::int64_t total, std::string unit, double log_every_s)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total), log_every_s_(log_every_s),
      tty_(isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()), last_print_(start_) {}

void Progress::Add(std::int64_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += n;
  Print(false);
}

void Progress::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  Print(true);
}

void Progress::Print(bool final) {
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const std::string line = FormatProgress(done_, total_, elapsed, unit_);
  if (tty_) {
    std::fprintf(stderr, "\r%s %s%s", label_.c_str(), line.c_str(), final ? "\n" : "");
    std::fflush(stderr);
  } else if (final || std::chrono::duration<double>(now - last_print_).count() >= log_every_s_) {
    Logger(label_)->info("{}", line);
    last_print_ = now;
  }
}

}  // namespace vmpc::data_collection
