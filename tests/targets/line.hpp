#pragma once
// Output lines of the target images (target_test.cpp, scenario_steps.cpp): built in a fixed
// buffer and written through platform.h (no stdio, no heap).
#include <cstdint>
#include <cstring>

#include "platform.h"

namespace holdfast::target_images {

/// A line of output built in a fixed buffer (no stdio, no heap).
class Line {
 public:
  Line& Text(const char* s) {
    while (*s && used_ + 2 < kSize) buffer_[used_++] = *s++;
    return *this;
  }
  Line& Space() { return Text(" "); }
  Line& Int(long value) {
    char digits[24];
    int n = 0;
    unsigned long magnitude = value < 0 ? 0ul - static_cast<unsigned long>(value) : static_cast<unsigned long>(value);
    do {
      digits[n++] = static_cast<char>('0' + magnitude % 10);
      magnitude /= 10;
    } while (magnitude != 0);
    if (value < 0) Text("-");
    char out[2] = {0, 0};
    while (n > 0) {
      out[0] = digits[--n];
      Text(out);
    }
    return *this;
  }
  /// The IEEE bits of a float (8 hex digits) or double (16), "0x…".
  Line& Bits(float value) {
    std::uint32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    return Hex(bits, 8);
  }
  Line& Bits(double value) {
    std::uint64_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    return Hex(bits, 16);
  }
  /// Fixed-point decimal with 6 decimals, for people (|value| < 9e12).
  Line& Fixed(double value) {
    if (!(value == value)) return Text("nan");
    if (value < 0) {
      Text("-");
      value = -value;
    }
    if (value > 9e12) return Text("inf");
    const auto micro = static_cast<std::uint64_t>(value * 1e6 + 0.5);
    Int(static_cast<long>(micro / 1000000u)).Text(".");
    char frac[7] = {0};
    std::uint64_t rest = micro % 1000000u;
    for (int i = 5; i >= 0; --i) {
      frac[i] = static_cast<char>('0' + rest % 10);
      rest /= 10;
    }
    return Text(frac);
  }
  void Emit() {
    buffer_[used_++] = '\n';
    buffer_[used_] = '\0';
    hf_write(buffer_);
    used_ = 0;
  }

 private:
  Line& Hex(std::uint64_t bits, int digits) {
    char out[19] = {'0', 'x'};
    for (int i = 0; i < digits; ++i) out[2 + i] = "0123456789abcdef"[(bits >> (4 * (digits - 1 - i))) & 0xf];
    out[2 + digits] = '\0';
    return Text(out);
  }
  static constexpr int kSize = 640;
  char buffer_[kSize];
  int used_ = 0;
};

}  // namespace holdfast::target_images
