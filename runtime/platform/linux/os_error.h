// The system call that failed last and its errno, kept by every platform component so that a
// status can always be explained in words ("socket(PF_CAN, SOCK_RAW, CAN_RAW): Address family
// not supported by protocol") without allocating.
#pragma once

#include <cstring>

namespace acas::platform {

struct OsError {
  const char* call = "";  // a string literal naming the call, "" while nothing failed
  int error = 0;          // errno of that call

  // strerror() of glibc returns its static table entry for every errno a system call sets.
  const char* text() const { return error == 0 ? "no error" : std::strerror(error); }
};

}  // namespace acas::platform
