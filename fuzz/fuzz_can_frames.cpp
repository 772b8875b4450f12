// CAN frames as received (drivers/can frame + canopen codec): each 16-byte chunk is one struct can_frame.
// Checks the receive path's contract: try_decode never throws, and whatever it accepts decode() accepts too.
#include <cstring>

#include "drivers/can/can_error.hpp"
#include "drivers/can/canopen.hpp"
#include "drivers/can/frame.hpp"
#include "fuzz/fuzz_support.hpp"

namespace co = grconv::can::canopen;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const ::can_filter filters[] = {grconv::can::function_code_filter(0x180), grconv::can::function_code_filter(0x700)};
  for (size_t at = 0; at + sizeof(::can_frame) <= size; at += sizeof(::can_frame)) {
    ::can_frame f;
    std::memcpy(&f, data + at, sizeof f);
    (void)grconv::can::passes_filters(filters, f);
    bool valid = true;
    try {
      grconv::can::validate_frame(f);
    } catch (const grconv::can::CanError&) {
      valid = false;
    }
    if (grconv::can::is_error_frame(f)) {
      try {
        (void)grconv::can::decode_error_frame(f);
      } catch (const grconv::Error&) {
      }
      continue;
    }
    if (valid) (void)grconv::can::describe(f);
    co::Message m;
    const co::DecodeResult r = co::try_decode(f, m);
    if (r.status == co::DecodeStatus::ok) {
      try {
        (void)co::decode(f);
      } catch (const grconv::Error&) {
        __builtin_trap();  // try_decode accepted a frame that decode refuses
      }
    }
  }
  return 0;
}
