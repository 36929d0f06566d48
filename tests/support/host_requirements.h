// What this host is declared able to run, so that a test skipped here for want of it fails
// instead (tools/host_requirements.sh derives the declaration from the machine; tools/test.sh
// exports it): ACAS_REQUIRE_KERNELS, the int8 / int16 kernels by name (avx2, avx512vnni, neon,
// neon-dot), and ACAS_REQUIRE_FEATURES, other capabilities (bf16: the AVX512_BF16 training
// kernel; can: a CAN interface in ACAS_TEST_CAN_IFACE; candump-tools: can-utils and python3-can).
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <string_view>
#include <vector>

namespace acas::testing {

// The comma-separated names in environment variable `variable` (none when it is unset or empty).
std::vector<std::string> required_names(const char* variable);
bool is_required(const char* variable, std::string_view name);

}  // namespace acas::testing

// In a test body or SetUp: skips with `reason`, unless ACAS_REQUIRE_FEATURES names `feature`,
// in which case the test fails, saying that this host was declared to run it.
#define ACAS_SKIP_UNLESS_REQUIRED(feature, reason)                                             \
  do {                                                                                         \
    if (::acas::testing::is_required("ACAS_REQUIRE_FEATURES", feature)) {                      \
      FAIL() << "ACAS_REQUIRE_FEATURES names " << (feature) << ", so this host must run this " \
             << "test, but: " << reason;                                                       \
    }                                                                                          \
    GTEST_SKIP() << reason;                                                                    \
  } while (false)
