#pragma once
/// The message of the vmpc::Error that `f` throws, or "<no error>": for
/// pinning error messages in tests.
#include <functional>
#include <string>

#include "vmpc/core/error.h"

namespace vmpc::testing {

inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

}  // namespace vmpc::testing
