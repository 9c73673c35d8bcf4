// Compiled with several Eigen vectorisation settings (tests/generated/CMakeLists.txt): every
// generated header asserts sizeof(Workspace) == kWorkspaceBytes, so a layout that depended on
// the flags would stop this build.
#include "bluerov2_heavy/bluerov2_heavy.hpp"
#include "koch2017/koch2017.hpp"
#include "koch2017_float/koch2017_float.hpp"
#include "koch2017_offset_free_lagged/koch2017_offset_free_lagged.hpp"

namespace holdfast::generated {
std::size_t LayoutProbe() noexcept {
  return sizeof(koch2017::Workspace) + sizeof(koch2017_float::Workspace) + sizeof(bluerov2_heavy::Workspace) +
         sizeof(koch2017_offset_free_lagged::Workspace);
}
}  // namespace holdfast::generated
