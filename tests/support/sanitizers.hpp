// Which sanitizers this test binary was built with (make asan), for the few checks whose
// behaviour a sanitizer's interceptors change.
#pragma once

// clang says so through __has_feature, g++ through __SANITIZE_ADDRESS__.
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define COMMAP_TEST_ASAN 1
#endif
#endif
#if !defined(COMMAP_TEST_ASAN) && defined(__SANITIZE_ADDRESS__)
#define COMMAP_TEST_ASAN 1
#endif
#ifndef COMMAP_TEST_ASAN
#define COMMAP_TEST_ASAN 0
#endif

namespace commap::test {

// AddressSanitizer intercepts mlockall and returns 0 without locking ("mlock is not supported
// with AddressSanitizer"), so under make asan a refused lock cannot be provoked: the binaries
// of that build (the robot's too) always report the lock as taken.
inline constexpr bool kMlockallIsIntercepted = COMMAP_TEST_ASAN != 0;

}  // namespace commap::test
