#pragma once
// Whether this test binary (and the programs of its build) runs under AddressSanitizer: ASan intercepts
// mlock/mlockall and makes them succeed without locking anything, so memory-locking checks cannot see a lock
// or a refusal there.
namespace grconv::testing {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kAddressSanitizer = true;
#else
inline constexpr bool kAddressSanitizer = false;
#endif
#else
inline constexpr bool kAddressSanitizer = false;
#endif

}  // namespace grconv::testing
