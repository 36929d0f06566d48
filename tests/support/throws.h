// Whether a call throws E with a message that contains every given part, as a gtest assertion
// result that shows the message it got. gmock's ThrowsMessage would do, but gmock is not in every
// build (the aarch64 cross build has gtest only).
#pragma once

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

namespace acas::testing {

template <typename E, typename F>
::testing::AssertionResult throws_with(F&& call, std::initializer_list<const char*> parts) {
  try {
    call();
  } catch (const E& e) {
    const std::string message = e.what();
    for (const char* part : parts) {
      if (message.find(part) == std::string::npos) {
        return ::testing::AssertionFailure()
               << "the message \"" << message << "\" lacks \"" << part << "\"";
      }
    }
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "nothing was thrown";
}

}  // namespace acas::testing
