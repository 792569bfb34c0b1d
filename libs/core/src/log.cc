#include "vmpc/core/log.h"

#include <mutex>

#include <spdlog/sinks/stdout_color_sinks.h>

#include "vmpc/core/error.h"

namespace vmpc {
namespace {

std::mutex& Mutex() {
  static std::mutex m;
  return m;
}

spdlog::level::level_enum& Level() {
  static spdlog::level::level_enum level = spdlog::level::info;
  return level;
}

std::shared_ptr<spdlog::sinks::sink> Sink() {
  // Logs go to stderr so that stdout stays clean for tables and summaries.
  static auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  return sink;
}

}  // namespace

std::shared_ptr<spdlog::logger> Logger(const std::string& component) {
  std::lock_guard<std::mutex> lock(Mutex());
  if (auto existing = spdlog::get(component)) return existing;
  auto logger = std::make_shared<spdlog::logger>(component, Sink());
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] [%n] %v");
  logger->set_level(Level());
  spdlog::register_logger(logger);
  return logger;
}

void SetLogLevel(std::string_view level) {
  static const char* kNames[] = {"trace", "debug", "info", "warn", "error", "off"};
  static const spdlog::level::level_enum kLevels[] = {
      spdlog::level::trace, spdlog::level::debug, spdlog::level::info,
      spdlog::level::warn,  spdlog::level::err,   spdlog::level::off};
  for (int i = 0; i < 6; ++i) {
    if (level == kNames[i]) {
      std::lock_guard<std::mutex> lock(Mutex());
      Level() = kLevels[i];
      spdlog::apply_all([&](std::shared_ptr<spdlog::logger> l) { l->set_level(kLevels[i]); });
      return;
    }
  }
  Fail("--log-level '", level, "' is not a level; valid values are: trace, debug, info, warn, error, off");
}

}  // namespace vmpc
