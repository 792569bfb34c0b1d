#pragma once
// Flags every subcommand shares: --config, --set, --log-level, --threads.
#include <atomic>
#include <charconv>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <CLI/CLI.hpp>

#include "vmpc/config/config_reader.h"
#include "vmpc/config/fields.h"

namespace vmpc::app {

struct CommonFlags {
  std::string config;             ///< --config FILE.toml
  std::vector<std::string> sets;  ///< --set key=value (repeatable)
  std::string log_level = "info";
  int threads = 0;
  /// "key=value" from the flags that stand for one config key (AddKeyFlag)
  std::vector<std::string> key_flags;
};

/// Adds the shared flags to a subcommand; `default_config` is used when
/// --config is not given (empty: built-in defaults only).
void AddCommonFlags(CLI::App* cmd, CommonFlags& flags, const std::string& default_config);

/// Sets up the process (threads, allocator, log level, MuJoCo handlers) and
/// loads the config with --set overrides applied, then the key flags'.
ConfigReader StartCommand(const CommonFlags& flags);

/// A flag that stands for one config key (its help names the key): given,
/// it sets the key after --set (the flag wins), typed as the flag is.
///   AddKeyFlag<int>(cmd, f->common, "--trajectories", "collect.trajectories", "number of trajectories");
template <typename T>
CLI::Option* AddKeyFlag(CLI::App* cmd, CommonFlags& common, const std::string& flag, const std::string& key,
                        const std::string& help) {
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    // read here, not by CLI11, whose 64-bit conversion saturates out-of-range values silently
    return cmd->add_option_function<std::string>(
        flag,
        [&common, key, flag](const std::string& text) {
          T value{};
          const char* end = text.data() + text.size();
          const auto [stop, ec] = std::from_chars(text.data(), end, value);
          if (ec != std::errc() || stop != end)
            throw CLI::ValidationError(flag, "'" + (text.size() > 40 ? text.substr(0, 40) + "..." : text) +
                                                 "' is not an integer from " +
                                                 std::to_string(std::numeric_limits<T>::min()) + " to " +
                                                 std::to_string(std::numeric_limits<T>::max()));
          common.key_flags.push_back(key + "=" + fields_detail::Value(value));
        },
        help + " (" + key + ")");
  }
  return cmd->add_option_function<T>(
      flag,
      [&common, key](const T& value) {
        common.key_flags.push_back(key + "=" + fields_detail::Value(value));  // TOML: strings escaped
      },
      help + " (" + key + ")");
}

/// A --name / --no-name pair for one boolean config key.
void AddKeySwitch(CLI::App* cmd, CommonFlags& common, const std::string& name, const std::string& key,
                  const std::string& help);

/// Ctrl-C / SIGTERM set the returned flag (long work saves and stops at the
/// next safe point); a second one exits at once with 130.  Installs the
/// handlers on first use.
std::atomic<bool>* StopFlag();

/// An error message fit for a terminal: every line longer than `max_line`
/// characters is cut there and says how much was left out (a 10 MB config
/// value is not echoed whole).
std::string CutLongLines(const std::string& message, std::size_t max_line = 1000);

/// "vmpc <version>".
std::string ProgramVersion();

}  // namespace vmpc::app
