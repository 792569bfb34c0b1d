#pragma once
/// Progress of long work: a bar with rate and ETA on a terminal, plain
/// periodic log lines otherwise (CI, files).
///
///   Progress p("collect", 1000, "traj");
///   p.Add(1);              // thread-safe
///   p.Finish();
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace vmpc::data_collection {

/// "[########            ]  40/100  12.5 traj/min  ETA 4:48"
std::string FormatProgress(std::int64_t done, std::int64_t total, double elapsed_s, const std::string& unit);

class Progress {
 public:
  Progress(std::string label, std::int64_t total, std::string unit, double log_every_s = 10.0);
  void Add(std::int64_t n = 1);
  void Finish();
  std::int64_t done() const { return done_; }

 private:
  void Print(bool final);
  std::string label_, unit_;
  std::int64_t total_, done_ = 0;
  double log_every_s_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_print_;
  std::mutex mutex_;
};

}  // namespace vmpc::data_collection
