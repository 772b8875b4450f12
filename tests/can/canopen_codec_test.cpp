#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>

#include "drivers/can/can_error.hpp"
#include "drivers/can/canopen.hpp"
#include "drivers/can/emcy.hpp"

namespace grconv::can::canopen {
namespace {

using grconv::can::describe;  // frames, next to canopen::describe(EmcyMessage)

bool same_frame(const ::can_frame& a, const ::can_frame& b) {
  return a.can_id == b.can_id && a.len == b.len && std::memcmp(a.data, b.data, a.len) == 0;
}

// encode → decode → encode gives the same frame, and decode gives the same message type.
void expect_round_trip(const Message& m) {
  const ::can_frame f = encode(m);
  const Message back = decode(f);
  EXPECT_EQ(back.index(), m.index());
  EXPECT_TRUE(same_frame(encode(back), f)) << describe(f);
}

TEST(CanOpenCodec, RoundTripsEveryMessageType) {
  expect_round_trip(NmtMessage{NmtCommand::start, 5});
  expect_round_trip(NmtMessage{NmtCommand::reset_communication, 0});
  expect_round_trip(SyncMessage{0});
  expect_round_trip(SyncMessage{240});
  expect_round_trip(EmcyMessage{3, 0x8611, 0x21, {1, 2, 3, 4, 5}});
  expect_round_trip(RpdoMessage{1, 0x000F, -123456789});
  expect_round_trip(TpdoMessage{127, 0x1637, 2'000'000'000});
  expect_round_trip(HeartbeatMessage{8, NmtState::operational});
  expect_round_trip(HeartbeatMessage{8, NmtState::boot_up});
  for (std::uint8_t size = 1; size <= 4; ++size)
    expect_round_trip(SdoRequest{4, SdoKind::download, 0x6060, 0,
                                 static_cast<std::uint32_t>(0x08u & ((1ull << (8 * size)) - 1)), size});
  expect_round_trip(SdoRequest{4, SdoKind::upload, 0x1000, 0, 0, 0});
  expect_round_trip(SdoResponse{4, SdoKind::download, 0x1017, 0, 0, 0});
  expect_round_trip(SdoResponse{4, SdoKind::upload, 0x1000, 0, 0x00020192, 4});
  expect_round_trip(SdoResponse{4, SdoKind::upload, 0x6061, 0, 8, 1});
  expect_round_trip(SdoAbort{4, true, 0x6060, 0, abort_code::value_range_exceeded});
  expect_round_trip(SdoAbort{4, false, 0x6060, 0, abort_code::general_error});
}

TEST(CanOpenCodec, WireLayoutMatchesCiA301) {
  const ::can_frame nmt = encode(NmtMessage{NmtCommand::start, 5});
  EXPECT_EQ(describe(nmt), "0x000 [2] 01 05");
  EXPECT_EQ(describe(encode(SyncMessage{7})), "0x080 [1] 07");
  EXPECT_EQ(describe(encode(SyncMessage{0})), "0x080 [0]");
  EXPECT_EQ(describe(encode(RpdoMessage{2, 0x000F, 0x01020304})), "0x202 [6] 0F 00 04 03 02 01");
  EXPECT_EQ(describe(encode(TpdoMessage{2, 0x0637, -1})), "0x182 [6] 37 06 FF FF FF FF");
  EXPECT_EQ(describe(encode(HeartbeatMessage{2, NmtState::pre_operational})), "0x702 [1] 7F");
  EXPECT_EQ(describe(encode(EmcyMessage{2, 0x8611, 0x21, {}})), "0x082 [8] 11 86 21 00 00 00 00 00");
  // Expedited download: 0x2F one byte, 0x2B two, 0x23 four (ccs 1, expedited, size indicated).
  EXPECT_EQ(describe(encode(SdoRequest{2, SdoKind::download, 0x6060, 0, 8, 1})), "0x602 [8] 2F 60 60 00 08 00 00 00");
  EXPECT_EQ(describe(encode(SdoRequest{2, SdoKind::download, 0x1017, 0, 20, 2})), "0x602 [8] 2B 17 10 00 14 00 00 00");
  EXPECT_EQ(describe(encode(SdoRequest{2, SdoKind::download, 0x6065, 0, 0x10000, 4})),
            "0x602 [8] 23 65 60 00 00 00 01 00");
  EXPECT_EQ(describe(encode(SdoRequest{2, SdoKind::upload, 0x1000, 0, 0, 0})), "0x602 [8] 40 00 10 00 00 00 00 00");
  EXPECT_EQ(describe(encode(SdoResponse{2, SdoKind::download, 0x6060, 0, 0, 0})), "0x582 [8] 60 60 60 00 00 00 00 00");
  EXPECT_EQ(describe(encode(SdoAbort{2, true, 0x6060, 0, 0x06090030})), "0x582 [8] 80 60 60 00 30 00 09 06");
}

struct BadFrame {
  canid_t id;
  std::uint8_t len;
  CanErrorKind kind;
  const char* why;
};

TEST(CanOpenCodec, RejectsMalformedFramesWithTypedErrors) {
  const BadFrame cases[] = {
      {0x000, 1, CanErrorKind::malformed_frame, "NMT"},       {0x000, 3, CanErrorKind::malformed_frame, "NMT"},
      {0x080, 2, CanErrorKind::malformed_frame, "SYNC"},      {0x083, 7, CanErrorKind::malformed_frame, "EMCY"},
      {0x181, 5, CanErrorKind::malformed_frame, "TPDO1"},     {0x181, 8, CanErrorKind::malformed_frame, "TPDO1"},
      {0x201, 4, CanErrorKind::malformed_frame, "RPDO1"},     {0x701, 0, CanErrorKind::malformed_frame, "heartbeat"},
      {0x701, 2, CanErrorKind::malformed_frame, "heartbeat"}, {0x581, 7, CanErrorKind::malformed_frame, "SDO"},
      {0x100, 6, CanErrorKind::unknown_cob_id, "TIME"},       {0x281, 6, CanErrorKind::unknown_cob_id, "PDO2"},
      {0x501, 6, CanErrorKind::unknown_cob_id, "PDO2..PDO4"}, {0x700, 1, CanErrorKind::unknown_cob_id, "node id 0"},
      {0x180, 6, CanErrorKind::unknown_cob_id, "node id 0"},  {0x7E5, 8, CanErrorKind::unknown_cob_id, "outside"},
      {0x042, 2, CanErrorKind::unknown_cob_id, "outside"},
  };
  for (const BadFrame& c : cases) {
    ::can_frame f{};
    f.can_id = c.id;
    f.len = c.len;
    f.data[0] = 0x05;  // a valid NMT state / command where one is looked at
    try {
      decode(f);
      ADD_FAILURE() << "accepted " << describe(f);
    } catch (const CanError& e) {
      EXPECT_EQ(e.kind(), c.kind) << describe(f) << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(c.why), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(describe(f)), std::string::npos) << "the error names the frame";
    }
  }
}

TEST(CanOpenCodec, RejectsBadContent) {
  ::can_frame f = encode(HeartbeatMessage{1, NmtState::operational});
  f.data[0] = 0x06;  // not an NMT state
  EXPECT_THROW(decode(f), CanError);
  f = encode(NmtMessage{NmtCommand::start, 1});
  f.data[0] = 0x03;  // not an NMT command
  EXPECT_THROW(decode(f), CanError);
  f.data[0] = 0x01;
  f.data[1] = 200;  // node id > 127
  EXPECT_THROW(decode(f), CanError);
  f = encode(SyncMessage{1});
  f.data[0] = 241;  // counter beyond 240
  EXPECT_THROW(decode(f), CanError);
  f = encode(SdoRequest{1, SdoKind::download, 0x6060, 0, 8, 1});
  f.data[0] = 0x21;  // segmented download: not supported
  EXPECT_THROW(decode(f), CanError);
  f.data[0] = 0xA0;  // block transfer
  EXPECT_THROW(decode(f), CanError);

  ::can_frame ext = encode(TpdoMessage{1, 0, 0});
  ext.can_id |= CAN_EFF_FLAG;
  try {
    decode(ext);
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::unknown_cob_id);
  }
  ::can_frame rtr = encode(HeartbeatMessage{1, NmtState::operational});
  rtr.can_id |= CAN_RTR_FLAG;
  EXPECT_THROW(decode(rtr), CanError);
  EXPECT_THROW(decode(make_bus_off_frame()), CanError);
}

TEST(CanOpenCodec, EncodingRejectsBadArguments) {
  EXPECT_THROW(encode(TpdoMessage{0, 0, 0}), CanError);
  EXPECT_THROW(encode(TpdoMessage{128, 0, 0}), CanError);
  EXPECT_THROW(encode(SyncMessage{241}), CanError);
  EXPECT_THROW(encode(SdoRequest{1, SdoKind::download, 0x6060, 0, 0, 5}), CanError);
  EXPECT_THROW(encode(SdoRequest{1, SdoKind::download, 0x6060, 0, 0, 0}), CanError);
  EXPECT_NO_THROW(encode(NmtMessage{NmtCommand::stop, 0}));
}

TEST(CanOpenCodec, ExpeditedSdoMasksUnusedBytes) {
  ::can_frame f = encode(SdoRequest{1, SdoKind::download, 0x6060, 0, 8, 1});
  f.data[5] = 0xAA;  // garbage in the unused bytes of a 1-byte transfer
  const auto m = std::get<SdoRequest>(decode(f));
  EXPECT_EQ(m.size, 1);
  EXPECT_EQ(m.value, 8u);
}

TEST(CanOpenCodec, DescribesEmcy) {
  const EmcyMessage m{3, emcy_code::following_error, 0x21, {0xDE, 0xAD, 0, 0, 0}};
  const std::string s = describe(m);
  EXPECT_NE(s.find("node 3: 0x8611 following error"), std::string::npos) << s;
  EXPECT_NE(s.find("generic, device profile"), std::string::npos) << s;
  EXPECT_NE(s.find("DE AD 00 00 00"), std::string::npos) << s;
  EXPECT_STREQ(emcy_code_text(0x3299), "voltage");  // unknown code: its class
  EXPECT_STREQ(emcy_code_text(0x8199), "communication");
  EXPECT_STREQ(emcy_code_text(0xFF42), "device specific");
  EXPECT_STREQ(emcy_code_text(0x0000), "error reset or no error");
  EXPECT_EQ(error_register_text(0), "none");
}

// Bounded (2 s) randomized fuzz: random frames and mutated valid frames never crash the decoder; a refusal is
// typed (try_decode's status and decode()'s CanError kind agree, with a reason); whatever decodes re-encodes to
// a frame that decodes to the same message. The seed is printed, so a failure can be replayed.
TEST(CanOpenCodec, FuzzDecodeIsTotalAndStable) {
  const unsigned seed = std::random_device{}();
  SCOPED_TRACE("fuzz seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  const std::array<Message, 9> valid{Message{NmtMessage{NmtCommand::start, 3}},
                                     Message{SyncMessage{7}},
                                     Message{EmcyMessage{4, 0x2310, 0x03, {1, 2, 3, 4, 5}}},
                                     Message{RpdoMessage{2, 0x000F, -123456}},
                                     Message{TpdoMessage{8, 0x0637, 98765}},
                                     Message{HeartbeatMessage{5, NmtState::operational}},
                                     Message{SdoRequest{6, SdoKind::download, 0x1017, 0, 20, 2}},
                                     Message{SdoResponse{6, SdoKind::upload, 0x6064, 0, 42, 4}},
                                     Message{SdoAbort{1, true, 0x6060, 0, abort_code::value_range_exceeded}}};
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  unsigned long n = 0, ok = 0, malformed = 0, unknown = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    for (int i = 0; i < 1000; ++i, ++n) {
      ::can_frame f{};
      if (rng() % 2) {  // a valid frame with one field broken: DLC, a payload byte, or the node id
        f = encode(valid[rng() % valid.size()]);
        switch (rng() % 3) {
          case 0: f.len = static_cast<std::uint8_t>(rng() % 10); break;
          case 1: f.data[rng() % 8] = static_cast<std::uint8_t>(rng()); break;
          default: f.can_id = (f.can_id & 0x780u) | (rng() % 128); break;
        }
      } else {
        const unsigned flags = rng() % 16;
        f.can_id = rng() & (flags < 12 ? CAN_SFF_MASK : CAN_EFF_MASK);
        if (flags == 12) f.can_id |= CAN_EFF_FLAG;
        if (flags == 13) f.can_id |= CAN_RTR_FLAG;
        if (flags == 14) f.can_id |= CAN_ERR_FLAG;
        if (rng() % 2) f.can_id = (f.can_id & ~0x780u) | (0x80u * (rng() % 16));  // bias to real function codes
        f.len = static_cast<std::uint8_t>(rng() % 10);                            // includes 9: invalid
        for (auto& b : f.data) b = static_cast<std::uint8_t>(rng());
      }
      Message m;
      const DecodeResult r = try_decode(f, m);
      if (r.status != DecodeStatus::ok) {
        ASSERT_NE(r.reason, nullptr);
        ASSERT_GT(std::strlen(r.reason), 0u);
        (r.status == DecodeStatus::malformed ? malformed : unknown)++;
        if (n % 64 == 0) {  // the throwing form gives the same verdict (sampled: exceptions are slow)
          try {
            (void)decode(f);
            ADD_FAILURE() << "decode() accepted what try_decode refused: " << describe(f);
          } catch (const CanError& e) {
            ASSERT_EQ(e.kind(), r.status == DecodeStatus::malformed ? CanErrorKind::malformed_frame
                                                                    : CanErrorKind::unknown_cob_id)
                << describe(f) << ": " << e.what();
          }
        }
        continue;
      }
      ++ok;
      const ::can_frame again = encode(m);
      Message m2;
      ASSERT_EQ(try_decode(again, m2).status, DecodeStatus::ok) << describe(f);
      ASSERT_EQ(m2.index(), m.index()) << describe(f);
      ASSERT_TRUE(same_frame(encode(m2), again)) << describe(f);
    }
  }
  std::printf("  codec fuzz: %lu frames in 2 s: %lu decoded, %lu malformed, %lu unknown COB-ID\n", n, ok, malformed,
              unknown);
  EXPECT_GT(n, 10000u);
  EXPECT_GT(ok, 1000u) << "the fuzzer should also reach valid messages";
  EXPECT_GT(malformed, 1000u);
  EXPECT_GT(unknown, 100u);
}

}  // namespace
}  // namespace grconv::can::canopen
