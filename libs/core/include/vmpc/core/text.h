#pragma once
/// Small text helpers shared by error messages and the TOML files we write.
#include <cstdio>
#include <sstream>
#include <string>

namespace vmpc {

/// A range as a TOML / config list: "[8, 16, 32]"; floating-point values with
/// `precision` significant digits (9: a float read back is the same float).
template <typename Range>
std::string ListString(const Range& values, int precision = 9) {
  std::ostringstream os;
  os.precision(precision);
  os << "[";
  bool first = true;
  for (const auto& v : values) {
    os << (first ? "" : ", ") << v;
    first = false;
  }
  return os.str() + "]";
}

/// `x` with `digits` digits after the point ("%.*f"): the CSV and JSON
/// columns of the episode files.
inline std::string Fixed(double x, int digits = 3) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, x);
  return buf;
}

}  // namespace vmpc
