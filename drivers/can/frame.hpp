#pragma once
// Linux `struct can_frame` is the wire format everywhere (SocketCAN and the seqpacket test bus): 16 bytes,
// 11-bit or 29-bit ID with the CAN_EFF/RTR/ERR flags in can_id, payload length in `len`.
#include <linux/can.h>
#include <linux/can/error.h>

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>

namespace grconv::can {

inline constexpr std::size_t kFrameBytes = sizeof(::can_frame);
static_assert(kFrameBytes == CAN_MTU && kFrameBytes == 16, "struct can_frame must be Linux's 16-byte frame");

// A classic data frame with a standard 11-bit ID; throws bad_argument when id > 0x7FF or more than 8 bytes.
::can_frame make_frame(canid_t id, std::initializer_list<std::uint8_t> data);

inline bool is_error_frame(const ::can_frame& f) { return (f.can_id & CAN_ERR_FLAG) != 0; }
inline bool is_extended(const ::can_frame& f) { return (f.can_id & CAN_EFF_FLAG) != 0; }
inline bool is_remote(const ::can_frame& f) { return (f.can_id & CAN_RTR_FLAG) != 0; }

// Throws malformed_frame when a frame could not be on a classic CAN bus: payload length > 8 or an 11-bit ID with
// bits above 0x7FF. (Padding and len8_dlc are not checked: senders are not required to zero them.)
void validate_frame(const ::can_frame& f);

// Software version of the kernel's CAN_RAW_FILTER: a frame passes when any filter matches
// ((id & mask) == (filter.id & mask), inverted by CAN_INV_FILTER). An empty list passes nothing; error frames
// never pass (they go through the error mask instead), exactly as af_can does.
bool passes_filters(std::span<const ::can_filter> filters, const ::can_frame& f);

// Filters a CANopen master needs: the function code in bits 7..10 with any node id, standard frames only.
::can_filter function_code_filter(canid_t function_code);

// "0x181 [6] 07 00 10 27 00 00" for logs and error messages (allocates: error paths only).
std::string describe(const ::can_frame& f);

// What an error frame (CAN_ERR_FLAG) reports, decoded from can_id classes and data[] details.
struct BusErrorReport {
  bool bus_off = false;
  bool error_passive = false;   // RX or TX error counter reached 128
  bool error_warning = false;   // RX or TX error counter reached 96
  bool back_to_active = false;  // CAN_ERR_CRTL_ACTIVE
  bool restarted = false;       // the controller was restarted after bus-off
  bool tx_timeout = false;
  bool lost_arbitration = false;
  bool no_ack = false;
  bool protocol_violation = false;
  bool transceiver_fault = false;
  bool bus_error = false;
  bool rx_overflow = false;
  bool tx_overflow = false;
  std::uint8_t tx_error_count = 0;  // data[6]
  std::uint8_t rx_error_count = 0;  // data[7]
};

// Throws malformed_frame if `f` is not an error frame.
BusErrorReport decode_error_frame(const ::can_frame& f);
std::string describe(const BusErrorReport& r);

// Builds error frames, for the simulated bus and for tests of the error paths.
::can_frame make_bus_off_frame();
::can_frame make_error_passive_frame(std::uint8_t tx_errors, std::uint8_t rx_errors);

// The error classes a driver subscribes to by default (CAN_RAW_ERR_FILTER): everything that changes the bus state.
inline constexpr can_err_mask_t kDefaultErrorMask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_BUSOFF |
                                                    CAN_ERR_RESTARTED | CAN_ERR_ACK | CAN_ERR_TRX;

}  // namespace grconv::can
