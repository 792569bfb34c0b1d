#pragma once
// Flags every subcommand shares: --config, --set, --log-level, --threads.
#include <atomic>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "vmpc/config/config_reader.h"

namespace vmpc::app {

struct CommonFlags {
  std::string config;             ///< --config FILE.toml
  std::vector<std::string> sets;  ///< --set key=value (repeatable)
  std::string log_level = "info";
  int threads = 0;
};

/// Adds the shared flags to a subcommand; `default_config` is used when
/// --config is not given (empty: built-in defaults only).
void AddCommonFlags(CLI::App* cmd, CommonFlags& flags, const std::string& default_config);

/// Sets up the process (threads, allocator, log level, MuJoCo handlers) and
/// loads the config with --set overrides applied.
ConfigReader StartCommand(const CommonFlags& flags);

/// Overrides `key` with a flag's value when the flag was given.
template <typename T>
void OverrideIf(ConfigReader& cfg, const std::string& key, const std::optional<T>& value) {
  if (!value) return;
  std::ostringstream os;
  if constexpr (std::is_same_v<T, std::string>)
    os << '"' << *value << '"';
  else if constexpr (std::is_same_v<T, bool>)
    os << (*value ? "true" : "false");
  else
    os << *value;
  cfg.Override(key + "=" + os.str());
}

/// Ctrl-C / SIGTERM set the returned flag (long work saves and stops at the
/// next safe point); a second one exits at once with 130.  Installs the
/// handlers on first use.
std::atomic<bool>* StopFlag();

/// "vmpc <version>".
std::string ProgramVersion();

}  // namespace vmpc::app
