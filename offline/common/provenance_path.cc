#include "offline/common/provenance_path.h"

#include <system_error>

namespace acas::offline {

std::string provenance_path(const std::filesystem::path& path) {
  std::error_code error;
  const std::filesystem::path relative = std::filesystem::proximate(path, error);
  return error ? path.string() : relative.generic_string();
}

}  // namespace acas::offline
