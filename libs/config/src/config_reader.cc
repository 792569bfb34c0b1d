#include "vmpc/config/config_reader.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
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
  std::map<std::string, std::string> origin;  // leaf key -> the included file that set it (not the top file's)
  // where a key's value came from, for messages
  std::string Where(const std::string& key) const {
    const auto it = origin.find(key);
    return it == origin.end() ? source : it->second + " (included by " + source + ")";
  }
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

// Why a value of the right TOML type was refused, for the message.
std::string WhyRefused(const toml::node& node, bool int32) {
  if (const auto* a = node.as_array()) {
    for (auto&& e : *a)
      if (std::string why = WhyRefused(e, int32); !why.empty()) return why;
    return "";
  }
  if (node.is_floating_point() && !std::isfinite(node.as_floating_point()->get())) return " (numbers must be finite)";
  if (int32 && node.is_integer()) {
    const std::int64_t v = node.as_integer()->get();
    if (v < INT32_MIN || v > INT32_MAX) return " (out of range: -2147483648 to 2147483647)";
  }
  return "";
}

std::string Show(const toml::node& node) {
  std::ostringstream os;
  node.visit([&](auto&& n) { os << n; });
  std::string s;  // strings come quoted, TOML-style: 'wide'; a long array on one line
  for (const char c : os.str()) {
    if (c == '\n') continue;
    if (c == ' ' && !s.empty() && s.back() == ' ') continue;
    s += c;
  }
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
      return std::isfinite(out);  // no key wants nan or inf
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

namespace {

toml::table ParseFile(const std::string& path) {
  const std::string text = ReadTextFile(path);
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    Fail(path, ":", where.line, ":", where.column, ": TOML syntax error: ", e.description());
  }
}

// `over` merged into `base`: tables key by key, any other value replaces; each leaf's file recorded
void MergeInto(toml::table& base, const toml::table& over, const std::string& prefix, const std::string& file,
               std::map<std::string, std::string>& origin) {
  for (auto&& [k, v] : over) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    toml::node* mine = base.get(k.str());
    if (v.is_table() && mine != nullptr && mine->is_table()) {
      MergeInto(*mine->as_table(), *v.as_table(), key, file, origin);
      continue;
    }
    // a replaced table's leaves no longer come from where they did
    for (auto it = origin.lower_bound(key + "."); it != origin.end() && it->first.rfind(key + ".", 0) == 0;)
      it = origin.erase(it);
    base.insert_or_assign(k.str(), v);
    std::vector<std::string> leaves;
    if (v.is_table())
      CollectLeaves(*v.as_table(), key, leaves);
    else
      leaves.push_back(key);
    for (const auto& leaf : leaves) origin[leaf] = file;
  }
}

// The file's table over the tables of the files it includes, in their order
toml::table LoadWithIncludes(const std::string& path, std::vector<std::string>& chain,
                             std::map<std::string, std::string>& origin) {
  std::error_code ec;
  const std::string id = std::filesystem::weakly_canonical(path, ec).string();
  if (std::find(chain.begin(), chain.end(), id) != chain.end()) {
    std::string cycle;
    for (const auto& c : chain) cycle += c + " -> ";
    Fail(path, ": include cycle: ", cycle, id, "; a config may include a file only once on its way");
  }
  chain.push_back(id);
  toml::table own = ParseFile(path);
  toml::table out;
  if (const toml::node* inc = own.get("include")) {
    std::vector<std::string> names;
    bool ok = inc->is_string() || inc->is_array();
    if (inc->is_string()) names.push_back(inc->as_string()->get());
    if (const auto* a = inc->as_array())
      for (auto&& e : *a) {
        ok = ok && e.is_string();
        if (e.is_string()) names.push_back(e.as_string()->get());
      }
    VMPC_CHECK(ok, path, ": include must be a file name or a list of them (relative to this file), got ",
               TypeName(*inc), " ", Show(*inc));
    for (const auto& name : names) {
      const std::string file = (std::filesystem::path(path).parent_path() / name).lexically_normal().string();
      VMPC_CHECK(std::filesystem::exists(file), path, ": include = \"", name, "\": no such file ", file);
      MergeInto(out, LoadWithIncludes(file, chain, origin), "", file, origin);
    }
    own.erase("include");
  }
  MergeInto(out, own, "", path, origin);
  chain.pop_back();
  return out;
}

}  // namespace

ConfigReader ConfigReader::FromFile(const std::string& path) {
  auto state = std::make_unique<State>();
  state->source = path;
  std::vector<std::string> chain;
  state->table = LoadWithIncludes(path, chain, state->origin);
  for (auto it = state->origin.begin(); it != state->origin.end();)  // the top file's keys are named by `source`
    it = it->second == path ? state->origin.erase(it) : std::next(it);
  return ConfigReader(std::move(state));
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

void ConfigReader::MarkKnown(const std::string& key) {
  VMPC_CHECK(ValidKey(key), "ConfigReader::MarkKnown: invalid key '", key, "'");
  state_->used.insert(key);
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
                                    : state_->Where(key);
      Fail(where, ": key '", key, "' must be ", NameOf<T>(), ", got ", TypeName(*node), " ", Show(*node),
           std::is_same_v<T, std::string> || std::is_same_v<T, bool> ? "" : WhyRefused(*node, std::is_same_v<T, int>));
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
    msg << (i ? "\n" : "") << (cli ? "--set " + key : state_->Where(key)) << ": unknown key '" << key << "'";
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
