#pragma once
/// @file
/// Emission of a generated controller: a pure function from the generator's results to file
/// texts. No clock, no host path, shortest round-trip numbers, `\n` line endings, so the
/// same inputs always give the same bytes. WriteFilesAtomically() (write.hpp) puts them on disk.

#include <string>
#include <vector>

#include "holdfast/gen/generate.hpp"

namespace holdfast::gen {

struct EmittedFile {
  std::string relative_path;  ///< e.g. "koch2017.hpp"
  std::string text;
};

/// The controller sources: <name>.hpp, <name>.cpp, CMakeLists.txt.
std::vector<EmittedFile> EmitController(const GeneratedController& controller);

/// Shortest text that parses back (strtod) to exactly `value`, always with a '.' or an
/// exponent, so it reads as a floating-point literal. Throws on non-finite values.
std::string FormatDouble(double value);

/// Shortest text that parses back (strtof) to exactly `value`, with the `f` suffix.
std::string FormatFloat(float value);

}  // namespace holdfast::gen
