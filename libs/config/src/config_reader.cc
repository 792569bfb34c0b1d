#include "vmpc/config/config_reader.h"

#include <map>
#include <sstream>

#include <toml++/toml.h>

#include "vmpc/core/error.h"
#include "vmpc/core/fs.h"
#include "vmpc/core/hash.h"

namespace vmpc {

struct ConfigReader::State {
  toml::table table;
  std::string source = "<defaults>";
  std::set<std::string> overridden;  // keys set on the command line
  std::set<std::string> used;        // keys asked for
  toml::table effective;
};

namespace {

std::vector<std::string> SplitKey(const std::string& key) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream ss(key);
  while (std::getline(ss, part, '.')) parts.push_back(part);
  return parts;
}

bool ValidKey(const std::string& key) {
  if (key.empty() || key.front() == '.' || key.back() == '.') return false;
  for (const auto& part : SplitKey(key)) {
    if (part.empty()) return false;
    for (char c : part)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  }
  return true;
}

const char* TypeName(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date/time";
  }
}

std::string Show(const toml::node& node) {
  std::ostringstream os;
  node.visit([&](auto&& n) { os << n; });
  std::string s = os.str();  // strings come quoted, TOML-style: 'wide'
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

// Inserts value at a dotted path, creating tables on the way.
void InsertAt(toml::table& root, const std::vector<std::string>& parts, toml::node&& value,
              const std::string& key) {
  toml::table* t = &root;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* child = t->get(parts[i]);
    if (!child) {
      t->insert(parts[i], toml::table{});
      child = t->get(parts[i]);
    }
    VMPC_CHECK(child->is_table(), "cannot set '", key, "': '", parts[i], "' is not a table");
    t = child->as_table();
  }
  t->insert_or_assign(parts.back(), std::move(value));
}

void CollectLeaves(const toml::table& t, const std::string& prefix, std::vector<std::string>& out) {
  for (auto&& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (v.is_table())
      CollectLeaves(*v.as_table(), key, out);
    else
      out.push_back(key);
  }
}

template <typename T>
struct Traits;

template <>
struct Traits<bool> {
  static constexpr const char* kName = "a boolean";
  static bool From(const toml::node& n, bool& out) {
    if (!n.is_boolean()) return false;
    out = n.as_boolean()->get();
    return true;
  }
  static toml::value<bool> To(bool v) { return toml::value<bool>(v); }
};

template <>
struct Traits<std::int64_t> {
  static constexpr const char* kName = "an integer";
  static bool From(const toml::node& n, std::int64_t& out) {
    if (!n.is_integer()) return false;
    out = n.as_integer()->get();
    return true;
  }
  static toml::value<std::int64_t> To(std::int64_t v) { return toml::value<std::int64_t>(v); }
};

template <>
struct Traits<int> {
  static constexpr const char* kName = "an integer";
  static bool From(const toml::node& n, int& out) {
    if (!n.is_integer()) return false;
    const std::int64_t v = n.as_integer()->get();
    if (v < INT32_MIN || v > INT32_MAX) return false;
    out = static_cast<int>(v);
    return true;
  }
  static toml::value<std::int64_t> To(int v) { return toml::value<std::int64_t>(v); }
};

template <>
struct Traits<double> {
  static constexpr const char* kName = "a number";
  static bool From(const toml::node& n, double& out) {
    if (n.is_floating_point()) {
      out = n.as_floating_point()->get();
      return true;
    }
    if (n.is_integer()) {
      out = static_cast<double>(n.as_integer()->get());
      return true;
    }
    return false;
  }
  static toml::value<double> To(double v) { return toml::value<double>(v); }
};

template <>
struct Traits<std::string> {
  static constexpr const char* kName = "a string";
  static bool From(const toml::node& n, std::string& out) {
    if (!n.is_string()) return false;
    out = n.as_string()->get();
    return true;
  }
  static toml::value<std::string> To(const std::string& v) { return toml::value<std::string>(v); }
};

template <typename E>
struct Traits<std::vector<E>> {
  static std::string Name() { return std::string("an array of ") + ElemName(); }
  static const char* ElemName() {
    if constexpr (std::is_same_v<E, double>) return "numbers";
    if constexpr (std::is_same_v<E, std::int64_t>) return "integers";
    if constexpr (std::is_same_v<E, std::string>) return "strings";
    if constexpr (std::is_same_v<E, std::vector<double>>) return "arrays of numbers";
    return "values";
  }
  static bool From(const toml::node& n, std::vector<E>& out) {
    if (!n.is_array()) return false;
    out.clear();
    for (auto&& elem : *n.as_array()) {
      E e;
      if (!Traits<E>::From(elem, e)) return false;
      out.push_back(std::move(e));
    }
    return true;
  }
  static toml::array To(const std::vector<E>& v) {
    toml::array a;
    for (const auto& e : v) a.push_back(Traits<E>::To(e));
    return a;
  }
};

template <typename T>
std::string NameOf() {
  if constexpr (std::is_class_v<T> && !std::is_same_v<T, std::string>)
    return Traits<T>::Name();
  else
    return Traits<T>::kName;
}

}  // namespace

ConfigReader::ConfigReader() : state_(std::make_unique<State>()) {}
ConfigReader::ConfigReader(std::unique_ptr<State> state) : state_(std::move(state)) {}
ConfigReader::ConfigReader(ConfigReader&&) noexcept = default;
ConfigReader& ConfigReader::operator=(ConfigReader&&) noexcept = default;
ConfigReader::~ConfigReader() = default;

ConfigReader ConfigReader::FromString(std::string_view text, const std::string& source) {
  auto state = std::make_unique<State>();
  state->source = source;
  try {
    state->table = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    Fail(source, ":", where.line, ":", where.column, ": TOML syntax error: ", e.description());
  }
  return ConfigReader(std::move(state));
}

ConfigReader ConfigReader::FromFile(const std::string& path) {
  return FromString(ReadTextFile(path), path);
}

void ConfigReader::Override(const std::string& assignment) {
  const auto eq = assignment.find('=');
  VMPC_CHECK(eq != std::string::npos, "--set '", assignment, "' must have the form key.path=value");
  std::string key = assignment.substr(0, eq);
  std::string value = assignment.substr(eq + 1);
  while (!key.empty() && key.back() == ' ') key.pop_back();
  while (!value.empty() && value.front() == ' ') value.erase(value.begin());
  VMPC_CHECK(ValidKey(key), "--set '", assignment,
             "': the key must be dotted names of letters, digits, '_' or '-' (e.g. explore.sigma_xy)");
  toml::table parsed;
  bool as_toml = true;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    as_toml = false;
  }
  if (as_toml && parsed.get("v")) {
    toml::node* node = parsed.get("v");
    node->visit([&](auto&& n) { InsertAt(state_->table, SplitKey(key), std::move(n), key); });
  } else {
    InsertAt(state_->table, SplitKey(key), toml::value<std::string>(value), key);
  }
  state_->overridden.insert(key);
}

bool ConfigReader::Has(const std::string& key) const {
  return static_cast<bool>(state_->table.at_path(key));
}

const std::string& ConfigReader::source() const { return state_->source; }

template <typename T>
T ConfigReader::Get(const std::string& key, const T& fallback) {
  VMPC_CHECK(ValidKey(key), "ConfigReader::Get: invalid key '", key, "'");
  state_->used.insert(key);
  T out = fallback;
  if (const toml::node* node = state_->table.at_path(key).node()) {
    if (!Traits<T>::From(*node, out)) {
      const std::string where = state_->overridden.count(key)
                                    ? "--set " + key + " (overriding " + state_->source + ")"
                                    : state_->source;
      Fail(where, ": key '", key, "' must be ", NameOf<T>(), ", got ", TypeName(*node), " ", Show(*node));
    }
  }
  InsertAt(state_->effective, SplitKey(key), Traits<T>::To(out), key);
  return out;
}

template <typename T>
T ConfigReader::Require(const std::string& key) {
  VMPC_CHECK(Has(key), state_->source, ": required key '", key, "' is missing (", NameOf<T>(), ")");
  return Get<T>(key, T{});
}

void ConfigReader::CheckAllUsed() const {
  std::vector<std::string> leaves;
  CollectLeaves(state_->table, "", leaves);
  std::vector<std::string> unknown;
  for (const auto& k : leaves)
    if (!state_->used.count(k)) unknown.push_back(k);
  if (unknown.empty()) return;
  std::ostringstream msg;
  for (size_t i = 0; i < unknown.size(); ++i) {
    const std::string& key = unknown[i];
    const bool cli = state_->overridden.count(key) > 0;
    msg << (i ? "\n" : "") << (cli ? "--set " + key : state_->source) << ": unknown key '" << key << "'";
    // the known keys of the same section help to spot a typo
    const auto dot = key.rfind('.');
    const std::string section = dot == std::string::npos ? "" : key.substr(0, dot + 1);
    std::vector<std::string> known;
    for (const auto& u : state_->used)
      if (u.compare(0, section.size(), section) == 0 && u.find('.', section.size()) == std::string::npos)
        known.push_back(u.substr(section.size()));
    if (!known.empty()) {
      msg << "; valid keys" << (section.empty() ? "" : " in [" + section.substr(0, section.size() - 1) + "]")
          << " are: ";
      for (size_t j = 0; j < known.size(); ++j) msg << (j ? ", " : "") << known[j];
    }
  }
  Fail(msg.str());
}

std::string ConfigReader::EffectiveToml() const {
  std::ostringstream os;
  os << "# effective config (source: " << state_->source << ", command-line overrides applied)\n"
     << toml::toml_formatter(state_->effective) << "\n";
  return os.str();
}

std::string ConfigReader::Fingerprint() const {
  std::ostringstream os;
  os << toml::toml_formatter(state_->effective);
  return Fnv1a64Hex(os.str());
}

#define VMPC_INSTANTIATE(T)                                            \
  template T ConfigReader::Get<T>(const std::string&, const T&); \
  template T ConfigReader::Require<T>(const std::string&);
VMPC_INSTANTIATE(bool)
VMPC_INSTANTIATE(int)
VMPC_INSTANTIATE(std::int64_t)
VMPC_INSTANTIATE(double)
VMPC_INSTANTIATE(std::string)
VMPC_INSTANTIATE(std::vector<double>)
VMPC_INSTANTIATE(std::vector<std::int64_t>)
VMPC_INSTANTIATE(std::vector<std::string>)
VMPC_INSTANTIATE(std::vector<std::vector<double>>)
#undef VMPC_INSTANTIATE

}  // namespace vmpc
