// Options of the benchmark programs that are not Google Benchmark's own: taken out of argv before
// benchmark::Initialize sees (and refuses) them.
#pragma once

#include <cstring>
#include <string>

namespace acas::bench {

// Removes every --name=value from argv and returns the last value, or `fallback` if none.
inline std::string take_flag(int& argc, char** argv, const char* name,
                             const std::string& fallback) {
  const std::string prefix = std::string("--") + name + "=";
  std::string value = fallback;
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], prefix.c_str(), prefix.size()) == 0) {
      value = argv[i] + prefix.size();
    } else {
      argv[out++] = argv[i];
    }
  }
  argc = out;
  return value;
}

}  // namespace acas::bench
