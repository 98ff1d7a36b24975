// Whether this build is instrumented by AddressSanitizer or ThreadSanitizer (the
// dev and tsan presets): code runs 10-20 times slower and uses several times the
// memory, so tests that bound speed or memory scale or skip those bounds.
#pragma once

namespace endoswarm::test {

inline constexpr bool sanitized_build =
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
    true;
#else
    false;
#endif
#else
    false;
#endif

}  // namespace endoswarm::test
