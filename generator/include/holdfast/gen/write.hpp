#pragma once
/// @file
/// Writes emitted files into a folder atomically: everything goes to a fresh temporary folder
/// beside the target, which then replaces the target by rename. On any error the target is
/// left as it was and the temporary folder is removed, so there is never partial output.

#include <string>
#include <vector>

#include "holdfast/gen/emit.hpp"

namespace holdfast::gen {

/// Throws std::runtime_error naming the folder and the fix when it cannot write.
void WriteFilesAtomically(const std::string& folder, const std::vector<EmittedFile>& files);

}  // namespace holdfast::gen
