#pragma once
/// @file
/// SHA-256 (FIPS 180-4) of a byte string, as 64 lower-case hex digits. Used for the inputs
/// digest in the banner of emitted files.

#include <string>
#include <string_view>

namespace holdfast::gen {

std::string Sha256Hex(std::string_view bytes);

}  // namespace holdfast::gen
