#pragma once
/// @file
/// Strict TOML reading for the validation's files (scenarios, campaigns): every error names the
/// file, the field, the bad value and the fix; unknown keys are errors.

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#include "scenario.hpp"

namespace holdfast::validation {

class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& problem, const std::string& fix) const {
    throw std::invalid_argument(fmt::format("{}: {}: {}. Fix: {}", path_, field, problem, fix));
  }

  void RejectUnknown(const toml::table& table, const std::string& where, std::initializer_list<std::string_view> allowed) const {
    for (const auto& [key, node] : table) {
      if (std::find(allowed.begin(), allowed.end(), key.str()) != allowed.end()) continue;
      const bool table_node = node.is_table() || node.is_array_of_tables();
      const std::string name = table_node && where.empty() ? fmt::format("[{}]", key.str()) : std::string(key.str());
      Fail(where.empty() ? name : fmt::format("{}.{}", where, name),
           fmt::format("unknown {} (line {})", table_node ? "table" : "key", node.source().begin.line),
           fmt::format("remove it or use one of: {}", fmt::join(allowed, ", ")));
    }
  }

  double Number(const toml::table& table, const std::string& where, const char* key, double fallback, double lo, double hi,
                const char* fix) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return fallback;
    const std::string field = fmt::format("{}.{}", where, key);
    if (!node->is_number()) Fail(field, "expected a number", fix);
    const double value = *node->value<double>();
    if (!std::isfinite(value) || value < lo || value > hi) Fail(field, fmt::format("{} is outside [{}, {}]", value, lo, hi), fix);
    return value;
  }

  long Integer(const toml::table& table, const std::string& where, const char* key, long fallback, long lo, long hi,
               const char* fix) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return fallback;
    const std::string field = fmt::format("{}.{}", where, key);
    if (!node->is_integer()) Fail(field, "expected an integer", fix);
    const long value = static_cast<long>(*node->value<int64_t>());
    if (value < lo || value > hi) Fail(field, fmt::format("{} is outside [{}, {}]", value, lo, hi), fix);
    return value;
  }

  /// A duration in seconds in [0, hi] that is a whole number of 0.2 s (the thesis's sample time,
  /// which every generated controller's divides); `example` completes the fix, e.g. "5.0".
  double SampleMultiple(const toml::table& table, const std::string& where, const char* key, double hi, const char* fix,
                    const char* example) const {
    const double value = Number(table, where, key, 0.0, 0.0, hi, fix);
    if (std::abs(value / 0.2 - std::round(value / 0.2)) > 1e-9) {
      Fail(where.empty() ? std::string(key) : fmt::format("{}.{}", where, key), fmt::format("{} s is not a multiple of 0.2 s", value),
           fmt::format("use a whole number of 0.2 s, e.g. {}", example));
    }
    return value;
  }

  /// A 64-bit seed: a non-negative integer, or a string of decimal digits for the seeds TOML's
  /// signed integers cannot hold (2⁶³ and above; a campaign's runs.csv prints such seeds).
  std::uint64_t Seed(const toml::table& table, const std::string& where, const char* key, std::uint64_t fallback) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return fallback;
    const std::string field = fmt::format("{}.{}", where, key);
    const char* fix = "give a non-negative integer, or the seed in quotes (e.g. \"11649611428052835349\", as runs.csv prints it)";
    if (node->is_integer()) {
      const int64_t value = *node->value<int64_t>();
      if (value < 0) Fail(field, fmt::format("{} is negative", value), fix);
      return static_cast<std::uint64_t>(value);
    }
    if (!node->is_string()) Fail(field, "expected an integer or a string of digits", fix);
    const std::string_view text = *node->value<std::string_view>();
    std::uint64_t value = 0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (text.empty() || error != std::errc() || end != text.data() + text.size()) {
      Fail(field, fmt::format("\"{}\" is not a decimal integer in [0, 18446744073709551615]", text), fix);
    }
    return value;
  }

  bool Bool(const toml::table& table, const std::string& where, const char* key, bool fallback, const char* fix) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return fallback;
    if (!node->is_boolean()) Fail(fmt::format("{}.{}", where, key), "expected true or false", fix);
    return *node->value<bool>();
  }

  std::string String(const toml::table& table, const std::string& where, const char* key, const char* fix) const {
    const toml::node* node = table.get(key);
    const std::string field = fmt::format("{}.{}", where, key);
    if (node == nullptr) Fail(field, "missing field", fix);
    if (!node->is_string()) Fail(field, "expected a string", fix);
    return std::string(*node->value<std::string_view>());
  }

  const std::string& path() const { return path_; }

  /// The file's text as a table; a syntax error becomes a message with its line.
  toml::table Parse(const std::string& text) const {
    try {
      return toml::parse(text, path_);
    } catch (const toml::parse_error& e) {
      Fail(fmt::format("line {}", e.source().begin.line), fmt::format("TOML syntax error: {}", e.description()),
           "correct the syntax (https://toml.io)");
    }
  }

  std::string OptionalString(const toml::table& table, const std::string& where, const char* key, std::string fallback,
                             const char* fix) const {
    if (table.get(key) == nullptr) return fallback;
    return String(table, where, key, fix);
  }

  /// A number or an array of numbers, each in [lo, hi].
  std::vector<double> Numbers(const toml::node& node, const std::string& field, double lo, double hi, const char* fix) const {
    std::vector<double> out;
    const auto take = [&](const toml::node& item) {
      if (!item.is_number()) Fail(field, "expected a number or an array of numbers", fix);
      const double value = *item.value<double>();
      if (!std::isfinite(value) || value < lo || value > hi) Fail(field, fmt::format("{} is outside [{}, {}]", value, lo, hi), fix);
      out.push_back(value);
    };
    if (const toml::array* array = node.as_array()) {
      if (array->empty()) Fail(field, "empty array", fix);
      for (const toml::node& item : *array) take(item);
    } else {
      take(node);
    }
    return out;
  }

  /// An array of strings (any, distinct).
  std::vector<std::string> Strings(const toml::node& node, const std::string& field, const char* fix) const {
    const toml::array* array = node.as_array();
    if (array == nullptr || array->empty()) Fail(field, "expected a non-empty array of strings", fix);
    std::vector<std::string> out;
    for (const toml::node& item : *array) {
      if (!item.is_string()) Fail(field, "expected an array of strings", fix);
      std::string s(*item.value<std::string_view>());
      if (std::find(out.begin(), out.end(), s) != out.end()) Fail(field, fmt::format("\"{}\" is listed twice", s), fix);
      out.push_back(std::move(s));
    }
    return out;
  }

  std::vector<std::string> Names(const toml::table& table, const std::string& where, const char* key,
                                 std::initializer_list<std::string_view> allowed) const {
    const toml::node* node = table.get(key);
    const std::string field = fmt::format("{}.{}", where, key);
    const std::string fix = fmt::format("give a non-empty array of distinct names from: {}", fmt::join(allowed, ", "));
    if (node == nullptr) Fail(field, "missing field", fix);
    const toml::array* array = node->as_array();
    if (array == nullptr || array->empty()) Fail(field, "expected a non-empty array of strings", fix);
    std::vector<std::string> names;
    for (const toml::node& item : *array) {
      if (!item.is_string()) Fail(field, "expected an array of strings", fix);
      std::string name(*item.value<std::string_view>());
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) Fail(field, fmt::format("unknown name \"{}\"", name), fix);
      if (std::find(names.begin(), names.end(), name) != names.end()) Fail(field, fmt::format("\"{}\" is listed twice", name), fix);
      names.push_back(std::move(name));
    }
    return names;
  }

 private:
  std::string path_;
};

inline bool IsIdentifier(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'; });
}


/// The fault keys of a campaign case and of a scenario's [faults] (docs/scenarios.md):
/// parameter_spread, noise, noise_period, failed_thruster, measurement_delay; `extra` lists the
/// other keys the table may hold. Thruster names are checked when the run knows its vehicle.
FaultSpec ReadFaultKeys(const Reader& r, const toml::table& table, const std::string& where,
                        std::initializer_list<std::string_view> extra);

}  // namespace holdfast::validation
