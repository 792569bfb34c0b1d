#pragma once
/// Error helpers: misuse and bad input throw vmpc::Error with a message that
/// names the offending value and what was expected.
///
///   VMPC_CHECK(sigma > 0, "explore.sigma_xy must be > 0, got ", sigma);
///
/// Expected outcomes (a robot that reports an e-stop, an IK failure) are status
/// values, not exceptions.
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace vmpc {

/// The one exception type for user errors and misuse; caught in main() and tests.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

namespace detail {
template <typename... Args>
std::string StrCat(Args&&... args) {
  std::ostringstream os;
  (os << ... << std::forward<Args>(args));
  return os.str();
}
[[noreturn]] void ThrowError(const std::string& message);
}  // namespace detail

/// Concatenates its arguments with operator<< into one string.
template <typename... Args>
std::string StrCat(Args&&... args) {
  return detail::StrCat(std::forward<Args>(args)...);
}

/// Throws vmpc::Error with the concatenation of its arguments.
template <typename... Args>
[[noreturn]] void Fail(Args&&... args) {
  detail::ThrowError(detail::StrCat(std::forward<Args>(args)...));
}

}  // namespace vmpc

/// Throws vmpc::Error(message...) unless cond holds.
#define VMPC_CHECK(cond, ...)           \
  do {                                  \
    if (!(cond)) ::vmpc::Fail(__VA_ARGS__); \
  } while (0)
