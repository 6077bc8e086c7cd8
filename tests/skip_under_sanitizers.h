// The slowest end-to-end and whole-dataset tests (seconds in release, minutes in the
// sanitizer build at -O0) run in the release build only; the library code under them is
// exercised in both by smaller tests. Use as the first statement of a test.
#pragma once

#include <gtest/gtest.h>

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kUnderSanitizers = true;
#else
inline constexpr bool kUnderSanitizers = false;
#endif

#define SKIP_UNDER_SANITIZERS() \
  if (kUnderSanitizers) GTEST_SKIP() << "release build only: smaller tests cover this code under the sanitizers"
