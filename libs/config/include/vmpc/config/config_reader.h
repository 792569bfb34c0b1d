#pragma once
/// Reads a TOML config into typed values, with command-line overrides, strict
/// keys and the effective config for the run folder.
///
///   auto cfg = vmpc::ConfigReader::FromFile("configs/collect/sim.toml");
///   cfg.Override("explore.sigma_xy=0.05");          // from --set
///   opts.sigma_xy = cfg.Get<double>("explore.sigma_xy", 0.035);
///   cfg.CheckAllUsed();                              // unknown keys are errors
///   vmpc::WriteTextFile(out + "/config.toml", cfg.EffectiveToml());
///
/// Every error names the key and where it came from (the file, or the
/// command line) and what was expected.
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace vmpc {

class ConfigReader {
 public:
  /// Parses a TOML file.  A top-level `include = "base.toml"` (or a list,
  /// later ones winning) reads those files first, relative to this one, and
  /// this file's keys over theirs (tables merged key by key, any other value
  /// replaced); includes nest, a cycle is an error.  Messages about a key
  /// name the file that set it.  @throws vmpc::Error naming the file (and
  /// line) on a missing file, a syntax error or an include cycle.
  static ConfigReader FromFile(const std::string& path);
  /// Parses TOML text; `source` names it in messages.
  static ConfigReader FromString(std::string_view toml, const std::string& source);
  /// An empty config (every value takes its default).
  ConfigReader();

  ConfigReader(ConfigReader&&) noexcept;
  ConfigReader& operator=(ConfigReader&&) noexcept;
  ~ConfigReader();

  /// Applies `key.path=value`; the value is read as TOML (`3`, `0.5`, `true`,
  /// `"s"`, `[1, 2]`) and, if it is not valid TOML, as a bare string.
  /// @throws vmpc::Error on a malformed assignment.
  void Override(const std::string& assignment);

  /// The value at a dotted key, or `fallback` if absent.  Supported T: bool,
  /// int, std::int64_t, double, std::string, std::vector<double>,
  /// std::vector<std::int64_t>, std::vector<std::string>,
  /// std::vector<std::vector<double>>.  Integers are accepted for doubles.
  /// @throws vmpc::Error naming the key and the source if the type is wrong.
  template <typename T>
  T Get(const std::string& key, const T& fallback);

  /// Like Get but the key must be present.
  template <typename T>
  T Require(const std::string& key);

  /// True if the key is present (does not mark it used).
  bool Has(const std::string& key) const;

  /// Counts `key` as a valid key (CheckAllUsed lists it among its section's)
  /// without reading it or adding it to the effective config.
  void MarkKnown(const std::string& key);

  /// @throws vmpc::Error listing every key in the file or the overrides that
  /// no Get/Require asked for, with the known keys of its section.
  void CheckAllUsed() const;

  /// Every key read so far with its effective value (overrides and defaults
  /// included), as TOML.
  std::string EffectiveToml() const;

  /// A hash of the keys read so far and their effective values (not of
  /// where they came from): equal settings give equal fingerprints.  Read
  /// the keys that shape an output, take the fingerprint, then read the rest.
  std::string Fingerprint() const;

  /// Where the config came from ("configs/a.toml", or "<defaults>").
  const std::string& source() const;

 private:
  struct State;
  explicit ConfigReader(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace vmpc
