#include <gtest/gtest.h>

#include <array>

#include "drivers/can/can_error.hpp"
#include "drivers/can/frame.hpp"
#include "drivers/can/frame_socket.hpp"

namespace grconv::can {
namespace {

TEST(CanFrame, IsLinuxSixteenByteLayout) {
  EXPECT_EQ(sizeof(::can_frame), 16u);
  EXPECT_EQ(offsetof(::can_frame, len), 4u);
  EXPECT_EQ(offsetof(::can_frame, data), 8u);
}

TEST(CanFrame, MakeFrameChecksIdAndLength) {
  const ::can_frame f = make_frame(0x181, {1, 2, 3});
  EXPECT_EQ(f.can_id, 0x181u);
  EXPECT_EQ(f.len, 3);
  EXPECT_EQ(f.data[2], 3);
  try {
    make_frame(0x800, {});
    FAIL() << "0x800 is not an 11-bit id";
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::bad_argument);
  }
  EXPECT_THROW(make_frame(0x100, {1, 2, 3, 4, 5, 6, 7, 8, 9}), CanError);
}

TEST(CanFrame, ValidateRejectsImpossibleFrames) {
  ::can_frame f = make_frame(0x123, {1});
  EXPECT_NO_THROW(validate_frame(f));
  f.len = 9;
  try {
    validate_frame(f);
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::malformed_frame);
    EXPECT_NE(std::string(e.what()).find("payload length 9"), std::string::npos) << e.what();
  }
  f.len = 1;
  f.can_id = 0x1234;  // 11-bit frame with bit 12 set
  EXPECT_THROW(validate_frame(f), CanError);
  f.can_id = 0x1234 | CAN_EFF_FLAG;  // fine as a 29-bit id
  EXPECT_NO_THROW(validate_frame(f));
}

TEST(CanFrame, SoftwareFiltersFollowKernelSemantics) {
  const std::array<::can_filter, 1> tpdo{function_code_filter(0x180)};
  EXPECT_TRUE(passes_filters(tpdo, make_frame(0x181, {})));
  EXPECT_TRUE(passes_filters(tpdo, make_frame(0x1FF, {})));
  EXPECT_FALSE(passes_filters(tpdo, make_frame(0x201, {})));
  ::can_frame ext = make_frame(0x181, {});
  ext.can_id |= CAN_EFF_FLAG;
  EXPECT_FALSE(passes_filters(tpdo, ext)) << "the mask includes the EFF flag: 29-bit frames do not match";
  ::can_frame rtr = make_frame(0x181, {});
  rtr.can_id |= CAN_RTR_FLAG;
  EXPECT_FALSE(passes_filters(tpdo, rtr));

  const std::array<::can_filter, 1> everything_but_0x123{::can_filter{0x123 | CAN_INV_FILTER, CAN_SFF_MASK}};
  EXPECT_FALSE(passes_filters(everything_but_0x123, make_frame(0x123, {})));
  EXPECT_TRUE(passes_filters(everything_but_0x123, make_frame(0x124, {})));

  EXPECT_FALSE(passes_filters({}, make_frame(0x123, {}))) << "no filters: nothing passes (as CAN_RAW_FILTER with 0)";
  const std::array<::can_filter, 1> all{::can_filter{0, 0}};
  EXPECT_TRUE(passes_filters(all, make_frame(0x7FF, {})));
  EXPECT_FALSE(passes_filters(all, make_bus_off_frame())) << "error frames go through the error mask, not filters";
}

TEST(CanFrame, DecodesErrorFrames) {
  const BusErrorReport off = decode_error_frame(make_bus_off_frame());
  EXPECT_TRUE(off.bus_off);
  EXPECT_FALSE(off.error_passive);

  const BusErrorReport passive = decode_error_frame(make_error_passive_frame(130, 5));
  EXPECT_TRUE(passive.error_passive);
  EXPECT_FALSE(passive.bus_off);
  EXPECT_EQ(passive.tx_error_count, 130);
  EXPECT_EQ(passive.rx_error_count, 5);
  EXPECT_NE(describe(passive).find("error-passive (TEC 130, REC 5)"), std::string::npos) << describe(passive);

  ::can_frame warn{};
  warn.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_ACK;
  warn.len = CAN_ERR_DLC;
  warn.data[1] = CAN_ERR_CRTL_TX_WARNING;
  const BusErrorReport w = decode_error_frame(warn);
  EXPECT_TRUE(w.error_warning);
  EXPECT_TRUE(w.no_ack);
  EXPECT_FALSE(w.error_passive);

  EXPECT_THROW(decode_error_frame(make_frame(0x100, {})), CanError);
  ::can_frame short_err = make_bus_off_frame();
  short_err.len = 2;
  EXPECT_THROW(decode_error_frame(short_err), CanError);
}

TEST(CanFrame, FatalErrorFramesBecomeTypedErrors) {
  TransportStats stats;
  try {
    raise_if_fatal(make_bus_off_frame(), "test", stats);
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::bus_off);
  }
  try {
    raise_if_fatal(make_error_passive_frame(0, 140), "test", stats);
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::error_passive);
  }
  ::can_frame lost{};
  lost.can_id = CAN_ERR_FLAG | CAN_ERR_LOSTARB;
  lost.len = CAN_ERR_DLC;
  EXPECT_NO_THROW(raise_if_fatal(lost, "test", stats));
  EXPECT_EQ(stats.error_frames, 3u);
}

TEST(CanFrame, ShortWriteIsAnError) {
  EXPECT_NO_THROW(check_whole_write(16, 16, "x"));
  try {
    check_whole_write(8, 16, "can0");
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::short_write);
    EXPECT_NE(std::string(e.what()).find("wrote 8 of 16"), std::string::npos) << e.what();
  }
  EXPECT_THROW(check_whole_write(-1, 16, "x"), CanError);
}

TEST(CanFrame, DescribeIsReadable) {
  EXPECT_EQ(describe(make_frame(0x181, {0x37, 0x02})), "0x181 [2] 37 02");
  EXPECT_EQ(describe(make_bus_off_frame()), "ERR 0x040 [8] 00 00 00 00 00 00 00 00");
}

}  // namespace
}  // namespace grconv::can
