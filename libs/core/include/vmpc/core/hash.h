#pragma once
/// A stable, platform-independent hash (FNV-1a, 64 bit) for file names,
/// config fingerprints and splits.  Not cryptographic.
#include <cstdint>
#include <string>
#include <string_view>

namespace vmpc {

std::uint64_t Fnv1a64(std::string_view bytes);
/// 16 lowercase hex digits.
std::string Fnv1a64Hex(std::string_view bytes);

}  // namespace vmpc
