#include "holdfast/gen/write.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

namespace holdfast::gen {
namespace fs = std::filesystem;

namespace {

/// Removes a folder on scope exit unless released.
class TemporaryFolder {
 public:
  explicit TemporaryFolder(fs::path path) : path_(std::move(path)) {}
  ~TemporaryFolder() {
    std::error_code ignored;
    if (!path_.empty()) fs::remove_all(path_, ignored);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  const fs::path& path() const { return path_; }
  void Release() { path_.clear(); }

 private:
  fs::path path_;
};

}  // namespace

void WriteFilesAtomically(const std::string& folder, const std::vector<EmittedFile>& files) {
  if (folder.empty()) {
    throw std::runtime_error("WriteFilesAtomically(): the output folder is empty. Fix: pass --out <folder>");
  }
  // Every file lands inside the staging folder: a path that is absolute or climbs out with ".."
  // would be written beside it and outlive a failure.
  for (size_t i = 0; i < files.size(); ++i) {
    const fs::path relative(files[i].relative_path);
    const bool climbs = std::any_of(relative.begin(), relative.end(), [](const fs::path& part) { return part == ".."; });
    if (relative.empty() || relative.has_root_path() || climbs) {
      throw std::invalid_argument(fmt::format("WriteFilesAtomically(): file {} has the path \"{}\", which is not a path inside "
                                              "the output folder. Fix: emit a relative path without \"..\", e.g. \"koch2017.hpp\"",
                                              i + 1, files[i].relative_path));
    }
  }
  // "out/" names the folder "out" (its filename would be empty, and the staging folder would
  // land inside the target).
  fs::path target = fs::path(folder).lexically_normal();
  if (!target.has_filename() && target.has_relative_path()) target = target.parent_path();
  if (!target.has_filename() || target.filename() == "." || target.filename() == "..") {
    throw std::runtime_error(fmt::format("WriteFilesAtomically(): the output folder \"{}\" has no name of its own. Fix: pass "
                                         "the folder itself, e.g. --out generated/koch2017",
                                         folder));
  }
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (fs::exists(target) && !fs::is_directory(target)) {
    throw std::runtime_error(fmt::format("WriteFilesAtomically(): \"{}\" exists and is not a folder. Fix: choose another "
                                         "--out, or remove that file",
                                         target.string()));
  }
  fs::create_directories(parent, ec);
  if (ec) {
    throw std::runtime_error(fmt::format("WriteFilesAtomically(): cannot create the parent folder \"{}\" ({}). Fix: choose "
                                         "an --out folder in a writable location",
                                         parent.string(), ec.message()));
  }
  std::string pattern = (parent / (target.filename().string() + ".tmp-XXXXXX")).string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw std::runtime_error(fmt::format("WriteFilesAtomically(): cannot create a temporary folder in \"{}\" ({}). Fix: "
                                         "make that folder writable or choose another --out",
                                         parent.string(), std::strerror(errno)));
  }
  TemporaryFolder staging{fs::path(pattern)};
  for (const EmittedFile& file : files) {
    const fs::path path = staging.path() / file.relative_path;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(file.text.data(), static_cast<std::streamsize>(file.text.size()));
    out.close();
    if (!out) {
      throw std::runtime_error(fmt::format("WriteFilesAtomically(): writing \"{}\" failed. Fix: check free space and "
                                           "permissions in \"{}\"",
                                           path.string(), parent.string()));
    }
  }
  fs::permissions(staging.path(), fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                      fs::perms::others_read | fs::perms::others_exec, ec);

  // Swap: target → backup, staging → target, drop backup. A failure restores the target.
  const fs::path backup = parent / (target.filename().string() + ".old-" + staging.path().filename().string().substr(
                                                                             target.filename().string().size() + 5));
  const bool had_target = fs::exists(target);
  if (had_target) {
    fs::rename(target, backup, ec);
    if (ec) {
      throw std::runtime_error(fmt::format("WriteFilesAtomically(): cannot replace \"{}\" ({}). Fix: check permissions",
                                           target.string(), ec.message()));
    }
  }
  fs::rename(staging.path(), target, ec);
  if (ec) {
    std::error_code ignored;
    if (had_target) fs::rename(backup, target, ignored);
    throw std::runtime_error(fmt::format("WriteFilesAtomically(): cannot move the new files into \"{}\" ({}). Fix: check "
                                         "permissions",
                                         target.string(), ec.message()));
  }
  staging.Release();
  if (had_target) fs::remove_all(backup, ec);
}

}  // namespace holdfast::gen
