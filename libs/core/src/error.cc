#include "vmpc/core/error.h"

namespace vmpc::detail {

void ThrowError(const std::string& message) { throw Error(message); }

}  // namespace vmpc::detail
