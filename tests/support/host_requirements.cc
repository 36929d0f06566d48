#include "tests/support/host_requirements.h"

#include <algorithm>
#include <cstdlib>

namespace acas::testing {

std::vector<std::string> required_names(const char* variable) {
  std::vector<std::string> names;
  const char* value = std::getenv(variable);
  if (value == nullptr) {
    return names;
  }
  const std::string_view all(value);
  std::size_t begin = 0;
  while (begin <= all.size()) {
    const std::size_t end = std::min(all.find(',', begin), all.size());
    if (end > begin) {
      names.emplace_back(all.substr(begin, end - begin));
    }
    begin = end + 1;
  }
  return names;
}

bool is_required(const char* variable, std::string_view name) {
  const std::vector<std::string> names = required_names(variable);
  return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace acas::testing
