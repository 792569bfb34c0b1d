#pragma once
/// One field list per options struct.  A struct declares its fields once, as
/// a function template found by argument-dependent lookup next to it:
///
///   template <class V> void VisitFields(V& v, PredictorTrainOptions& o) {
///     v("train.batch_size", o.batch_size);
///     v("train.seed", o.seed);
///     v("model.height", o.height(), kFromData);        // LibTorch options: the accessor's reference
///   }
///
/// and that list drives every reader and writer of it:
///
///   ReadFields(cfg, o);                       // a config: strict keys and types, o's values the defaults
///   ReadFields(cfg, o, FieldUse::kRunFolder); // a run folder: every saved key required (but kAddedLater)
///   ReadFieldsAt(cfg, "sim.camera.front", c);  // one entry of a table of named entries
///   ReadFields(cfg, o, FieldUse::kConfig, FieldPart::kWithoutRunOnly);  // what goes into a fingerprint
///   WriteTextFile(dir + "/x.toml", FieldsToml(o));   // a run folder's TOML, in declaration order
///
/// Keys are dotted (`section.key`) as users write them; the effective config
/// of a run records each one read (ConfigReader::EffectiveToml).
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "vmpc/config/config_reader.h"
#include "vmpc/core/error.h"

namespace vmpc {

/// Where a field is read and written (bit flags).
enum FieldFlags : unsigned {
  kFieldDefault = 0,
  /// derived from the data (cameras, image size): in run folders, never in a
  /// config
  kFromData = 1u << 0,
  /// configures a run but is not saved with its model (initialisation only)
  kNotSaved = 1u << 1,
  /// saved in run folders written after the field was added: older folders
  /// lack it and read its default
  kAddedLater = 1u << 2,
  /// sets how a run goes, not what it makes (counts, workers): read after
  /// the command took its config's fingerprint (FieldPart::kRunOnly)
  kRunOnly = 1u << 3,
  /// added after data sets were made with its default: a config that does not
  /// set it leaves it out of its effective config, so that the fingerprints
  /// (data sets' config hashes) of the configs written before stay the same
  kOmittedUnlessSet = 1u << 4,
};

enum class FieldUse {
  kConfig,     ///< a config file + --set overrides: every key optional, the struct's values the defaults
  kRunFolder,  ///< a run folder's TOML: every saved key required, except kAddedLater ones
};

/// Which of a struct's fields a read takes: a command whose outputs carry the
/// fingerprint of the config that made them (a data set's config hash) reads
/// kWithoutRunOnly, takes ConfigReader::Fingerprint(), then reads kRunOnly.
enum class FieldPart { kAll, kWithoutRunOnly, kRunOnly };

namespace fields_detail {

template <typename T>
struct IsArray : std::false_type {};
template <typename T, std::size_t N>
struct IsArray<std::array<T, N>> : std::true_type {};

template <typename T>
void Read(ConfigReader& cfg, const std::string& key, T& field, bool required) {
  if constexpr (std::is_same_v<T, std::uint64_t>) {
    const std::int64_t v = required ? cfg.Require<std::int64_t>(key)
                                    : cfg.Get<std::int64_t>(key, static_cast<std::int64_t>(field));
    VMPC_CHECK(v >= 0, cfg.source(), ": ", key, " must be >= 0, got ", v);
    field = static_cast<std::uint64_t>(v);
  } else if constexpr (IsArray<T>::value) {  // numbers, a fixed count
    std::vector<double> v(field.begin(), field.end());
    v = required ? cfg.Require<std::vector<double>>(key) : cfg.Get(key, v);
    VMPC_CHECK(v.size() == field.size(), cfg.source(), ": key '", key, "' must have ", field.size(), " values, got ",
               v.size());
    for (std::size_t i = 0; i < field.size(); ++i) field[i] = static_cast<typename T::value_type>(v[i]);
  } else if constexpr (std::is_same_v<T, std::vector<int>>) {
    std::vector<std::int64_t> wide(field.begin(), field.end());
    wide = required ? cfg.Require<std::vector<std::int64_t>>(key) : cfg.Get(key, wide);
    field.assign(wide.begin(), wide.end());
  } else {
    field = required ? cfg.Require<T>(key) : cfg.Get<T>(key, field);
  }
}

inline std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof(esc), "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += esc;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

template <typename T>
std::string Value(const T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_same_v<T, std::string>) {
    return Quote(v);
  } else if constexpr (std::is_integral_v<T>) {
    return std::to_string(v);
  } else if constexpr (std::is_floating_point_v<T>) {  // the digits that read back equal
    std::ostringstream os;
    os.precision(std::is_same_v<T, float> ? 9 : 17);
    os << v;
    return os.str();
  } else {  // a vector or an array
    std::string out = "[";
    for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + Value(v[i]);
    return out + "]";
  }
}

}  // namespace fields_detail

/// Reads every field of `o` that `use` reads from `cfg` (VisitFields(v, o)
/// found by ADL).  kConfig: absent keys keep o's values; kRunFolder: absent
/// saved keys are errors naming the key and the file.  Unknown keys are left
/// to cfg.CheckAllUsed(); a value of the wrong type is an error naming key
/// and source.
template <typename Options>
void ReadFields(ConfigReader& cfg, Options& o, FieldUse use = FieldUse::kConfig, FieldPart part = FieldPart::kAll) {
  auto visit = [&](const char* key, auto& field, unsigned flags = kFieldDefault) {
    if (part != FieldPart::kAll && ((flags & kRunOnly) != 0) != (part == FieldPart::kRunOnly)) return;
    if (use == FieldUse::kConfig && (flags & kFromData)) return;
    if (use == FieldUse::kRunFolder && (flags & kNotSaved)) return;
    if ((flags & kOmittedUnlessSet) && !cfg.Has(key)) {
      cfg.MarkKnown(key);
      return;
    }
    fields_detail::Read(cfg, key, field, use == FieldUse::kRunFolder && !(flags & kAddedLater));
  };
  VisitFields(visit, o);
}

/// Reads the fields of one entry of a table of named entries (a camera:
/// `sim.camera.<name>`, `sawyer.camera.<name>`) from a config: the entry's
/// VisitFields names its keys relative to the entry (`"fovy"`), `prefix`
/// (`"sim.camera.front"`) goes in front of each.  Absent keys keep o's values.
template <typename Entry>
void ReadFieldsAt(ConfigReader& cfg, const std::string& prefix, Entry& o) {
  auto visit = [&](const char* key, auto& field, unsigned flags = kFieldDefault) {
    if (flags & kFromData) return;
    fields_detail::Read(cfg, prefix + "." + key, field, false);
  };
  VisitFields(visit, o);
}

/// The saved fields of `o` as TOML for a run folder: a [section] per key
/// prefix in the order the sections first appear, each with its keys in
/// declaration order (TOML opens a table once).  Configs are written by
/// ConfigReader::EffectiveToml.
template <typename Options>
std::string FieldsToml(const Options& o) {
  std::vector<std::pair<std::string, std::string>> sections;  // name, lines
  auto visit = [&](const char* key, const auto& field, unsigned flags = kFieldDefault) {
    if (flags & kNotSaved) return;
    const std::string k = key;
    const auto dot = k.rfind('.');
    const std::string name = dot == std::string::npos ? "" : k.substr(0, dot);
    auto it = std::find_if(sections.begin(), sections.end(), [&](const auto& s) { return s.first == name; });
    if (it == sections.end()) it = sections.insert(sections.end(), {name, ""});
    it->second += k.substr(dot + 1) + " = " + fields_detail::Value(field) + "\n";
  };
  // VisitFields takes the struct mutable (LibTorch's options give references
  // only through their non-const accessors); this visitor only reads
  VisitFields(visit, const_cast<Options&>(o));
  std::string out;
  for (const auto& [name, lines] : sections) out += (out.empty() ? "" : "\n") + ("[" + name + "]\n") + lines;
  return out;
}

}  // namespace vmpc
