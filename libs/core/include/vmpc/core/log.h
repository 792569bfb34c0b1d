#pragma once
/// The one logger accessor.  Include only from .cc files.
///
///   auto log = vmpc::Logger("dataset");
///   log->info("indexed {} trajectories", n);   // "[12:00:00.000] [info] [dataset] indexed 3 trajectories"
#include <memory>
#include <string>
#include <string_view>

#include <spdlog/spdlog.h>

namespace vmpc {

/// The logger of one component (created on first use, shared afterwards).
std::shared_ptr<spdlog::logger> Logger(const std::string& component);

/// Sets the level of every component's logger, present and future.
/// @throws vmpc::Error for a name other than trace, debug, info, warn, error, off.
void SetLogLevel(std::string_view level);

}  // namespace vmpc
