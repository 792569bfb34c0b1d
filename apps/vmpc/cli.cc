#include "cli.h"

#include <signal.h>
#include <unistd.h>

#include "vmpc/runtime/runtime.h"

namespace vmpc::app {
namespace {
std::atomic<bool> g_stop{false};
extern "C" void OnStopSignal(int) {
  if (g_stop.exchange(true)) _exit(130);  // a second Ctrl-C: stop now
}
}  // namespace

std::atomic<bool>* StopFlag() {
  static const bool installed = [] {
    signal(SIGINT, OnStopSignal);
    signal(SIGTERM, OnStopSignal);
    return true;
  }();
  (void)installed;
  return &g_stop;
}

std::string CutLongLines(const std::string& message, std::size_t max_line) {
  std::string out;
  std::size_t begin = 0;
  while (begin <= message.size()) {
    std::size_t end = message.find('\n', begin);
    if (end == std::string::npos) end = message.size();
    std::size_t n = end - begin;
    if (n > max_line) {
      std::size_t keep = max_line;
      while (keep > 0 && (static_cast<unsigned char>(message[begin + keep]) & 0xC0) == 0x80) --keep;  // whole UTF-8
      out.append(message, begin, keep);
      out += "... (" + std::to_string(n - keep) + " more characters)";
    } else {
      out.append(message, begin, n);
    }
    if (end == message.size()) break;
    out += '\n';
    begin = end + 1;
  }
  return out;
}

void AddCommonFlags(CLI::App* cmd, CommonFlags& flags, const std::string& default_config) {
  flags.config = default_config;
  cmd->add_option("--config", flags.config, "TOML config file (configs/...)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  cmd->add_option("--set", flags.sets, "override any config key: --set section.key=value (repeatable)");
  cmd->add_option("--log-level", flags.log_level, "trace, debug, info, warn, error, off")->capture_default_str();
  cmd->add_option("--threads", flags.threads, "intra-op threads (0 = one per core)")
      ->envname("VMPC_THREADS")
      ->capture_default_str();
}

void AddKeySwitch(CLI::App* cmd, CommonFlags& common, const std::string& name, const std::string& key,
                  const std::string& help) {
  // CLI11 counts --name as +1 and --no-name as -1
  cmd->add_flag_function(
      "--" + name + ",!--no-" + name,
      [&common, key](std::int64_t count) { common.key_flags.push_back(key + (count > 0 ? "=true" : "=false")); },
      help + " (" + key + ")");
}

ConfigReader StartCommand(const CommonFlags& flags) {
  ProcessOptions process;
  process.log_level = flags.log_level;
  process.num_threads = flags.threads;
  SetUpProcess(process);
  ConfigReader cfg = flags.config.empty() ? ConfigReader() : ConfigReader::FromFile(flags.config);
  for (const auto& s : flags.sets) cfg.Override(s);
  for (const auto& s : flags.key_flags) cfg.Override(s);
  return cfg;
}

std::string ProgramVersion() { return std::string("vmpc ") + VMPC_VERSION; }

}  // namespace vmpc::app
