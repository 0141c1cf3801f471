#pragma once

// Monte Carlo tests whose statistics need many long runs take minutes under AddressSanitizer
// (about 5x slower at -O1): they run in the normal build only. The sanitizer build still
// exercises the same code through the shorter tests of the same estimators.
#include <gtest/gtest.h>

// GCC defines __SANITIZE_ADDRESS__; clang 14 only answers __has_feature.
#if defined(__SANITIZE_ADDRESS__)
#define SLAMLAB_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SLAMLAB_UNDER_ASAN 1
#endif
#endif

#if defined(SLAMLAB_UNDER_ASAN)
#define SLAMLAB_SKIP_UNDER_SANITIZERS() \
  GTEST_SKIP() << "statistical test: runs in the normal build (too slow under the sanitizers)"
#else
#define SLAMLAB_SKIP_UNDER_SANITIZERS() static_cast<void>(0)
#endif

// The longest of the other tests (half a minute or more under the sanitizers, which keep CI
// inside its time): the normal build runs them; the sanitizer build runs the shorter tests
// of the same code, named in `covered_by`.
#if defined(SLAMLAB_UNDER_ASAN)
#define SLAMLAB_NORMAL_BUILD_ONLY(covered_by) \
  GTEST_SKIP() << "long: runs in the normal build; under the sanitizers " covered_by
#else
#define SLAMLAB_NORMAL_BUILD_ONLY(covered_by) static_cast<void>(0)
#endif
