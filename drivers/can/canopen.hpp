#pragma once
// The CANopen (CiA 301) subset a CiA 402 position-mode master needs, as plain messages, and their codec.
// Pre-defined connection set, 11-bit COB-IDs: function code (bits 7..10) + node id (1..127).
// PDO mapping is fixed by this project (both master and simulated drive use it; docs/can.md):
//   RPDO1 (0x200+n, 6 bytes): control word 0x6040 (u16) + target position 0x607A (i32)
//   TPDO1 (0x180+n, 6 bytes): status word 0x6041 (u16) + position actual value 0x6064 (i32)
#include <array>
#include <cstdint>
#include <string>
#include <variant>

#include "drivers/can/frame.hpp"

namespace grconv::can::canopen {

inline constexpr std::uint8_t kMaxNodeId = 127;

namespace cob {
inline constexpr canid_t nmt = 0x000;
inline constexpr canid_t sync = 0x080;  // node 0 of the 0x080 block
inline constexpr canid_t emcy = 0x080;  // + node
inline constexpr canid_t time = 0x100;
inline constexpr canid_t tpdo1 = 0x180;   // drive → master
inline constexpr canid_t rpdo1 = 0x200;   // master → drive
inline constexpr canid_t sdo_tx = 0x580;  // server (drive) → client (master)
inline constexpr canid_t sdo_rx = 0x600;  // client → server
inline constexpr canid_t heartbeat = 0x700;
}  // namespace cob

enum class NmtCommand : std::uint8_t {
  start = 0x01,
  stop = 0x02,
  enter_pre_operational = 0x80,
  reset_node = 0x81,
  reset_communication = 0x82,
};

enum class NmtState : std::uint8_t {
  boot_up = 0x00,
  stopped = 0x04,
  operational = 0x05,
  pre_operational = 0x7F,
};

const char* to_string(NmtCommand c);
const char* to_string(NmtState s);

// Object dictionary entries this master writes or reads.
namespace od {
inline constexpr std::uint16_t producer_heartbeat_time = 0x1017;  // u16 ms
inline constexpr std::uint16_t controlword = 0x6040;
inline constexpr std::uint16_t statusword = 0x6041;
inline constexpr std::uint16_t modes_of_operation = 0x6060;  // i8: 8 = cyclic synchronous position
inline constexpr std::uint16_t modes_of_operation_display = 0x6061;
inline constexpr std::uint16_t position_actual_value = 0x6064;
inline constexpr std::uint16_t following_error_window = 0x6065;  // u32 counts
inline constexpr std::uint16_t target_position = 0x607A;
inline constexpr std::uint16_t device_type = 0x1000;
inline constexpr std::int8_t mode_cyclic_sync_position = 8;
inline constexpr std::int8_t mode_profile_position = 1;
}  // namespace od

struct NmtMessage {
  NmtCommand command;
  std::uint8_t node;  // 0 = all nodes
};
struct SyncMessage {
  std::uint8_t counter;  // 0 = no counter (DLC 0), else 1..240 (DLC 1)
};
struct EmcyMessage {
  std::uint8_t node;
  std::uint16_t error_code;     // 0x0000 = error reset / no error
  std::uint8_t error_register;  // object 0x1001
  std::array<std::uint8_t, 5> manufacturer{};
};
struct RpdoMessage {
  std::uint8_t node;
  std::uint16_t controlword;
  std::int32_t target_position;
};
struct TpdoMessage {
  std::uint8_t node;
  std::uint16_t statusword;
  std::int32_t actual_position;
};
struct HeartbeatMessage {
  std::uint8_t node;
  NmtState state;
};

// Expedited SDO only (≤ 4 bytes): what a position-mode set-up needs. Segmented and block transfers are refused.
enum class SdoKind : std::uint8_t { download, upload };
struct SdoRequest {  // client → server (0x600 + node)
  std::uint8_t node;
  SdoKind kind;
  std::uint16_t index;
  std::uint8_t subindex;
  std::uint32_t value;  // download only
  std::uint8_t size;    // download: 1..4 bytes
};
struct SdoResponse {  // server → client (0x580 + node)
  std::uint8_t node;
  SdoKind kind;  // download: confirmation; upload: carries value/size
  std::uint16_t index;
  std::uint8_t subindex;
  std::uint32_t value;
  std::uint8_t size;
};
struct SdoAbort {  // either direction
  std::uint8_t node;
  bool from_server;
  std::uint16_t index;
  std::uint8_t subindex;
  std::uint32_t code;
};

using Message = std::variant<NmtMessage, SyncMessage, EmcyMessage, RpdoMessage, TpdoMessage, HeartbeatMessage,
                             SdoRequest, SdoResponse, SdoAbort>;

// ---- encoding (bad arguments throw CanError(bad_argument)) ----
::can_frame encode(const NmtMessage& m);
::can_frame encode(const SyncMessage& m);
::can_frame encode(const EmcyMessage& m);
::can_frame encode(const RpdoMessage& m);
::can_frame encode(const TpdoMessage& m);
::can_frame encode(const HeartbeatMessage& m);
::can_frame encode(const SdoRequest& m);
::can_frame encode(const SdoResponse& m);
::can_frame encode(const SdoAbort& m);
::can_frame encode(const Message& m);

// ---- decoding ----
enum class DecodeStatus : std::uint8_t { ok, malformed, unknown_cob_id };
struct DecodeResult {
  DecodeStatus status = DecodeStatus::ok;
  const char* reason = "";  // static text: no allocation on the receive path
};

// Never throws and never allocates: the master's receive loop uses this.
DecodeResult try_decode(const ::can_frame& frame, Message& out);
// Throws CanError(malformed_frame | unknown_cob_id) naming the frame and the reason.
Message decode(const ::can_frame& frame);

// SDO abort codes (CiA 301 §7.2.4.3.17) a drive may send, as text.
const char* sdo_abort_text(std::uint32_t code);
namespace abort_code {
inline constexpr std::uint32_t command_specifier_invalid = 0x05040001;
inline constexpr std::uint32_t unsupported_access = 0x06010000;
inline constexpr std::uint32_t read_only = 0x06010002;
inline constexpr std::uint32_t object_does_not_exist = 0x06020000;
inline constexpr std::uint32_t length_mismatch = 0x06070010;
inline constexpr std::uint32_t value_range_exceeded = 0x06090030;
inline constexpr std::uint32_t general_error = 0x08000000;
inline constexpr std::uint32_t device_state = 0x08000022;
}  // namespace abort_code

}  // namespace grconv::can::canopen
