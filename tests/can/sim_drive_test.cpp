#include <gtest/gtest.h>

#include "drivers/can/canopen.hpp"
#include "drivers/can/emcy.hpp"
#include "drivers/can/sim_drive.hpp"

namespace grconv::can {
namespace {

using canopen::NmtState;
using cia402::State;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// One simulated drive driven by hand, frame by frame, with a fake clock.
class SimDriveHarness : public ::testing::Test {
 protected:
  SimDriveHarness() : bus_(std::vector<SimDriveConfig>{config()}) { out_.reserve(64); }

  static SimDriveConfig config() {
    SimDriveConfig c;
    c.node_id = 5;
    c.initial_counts = 1000;
    c.min_counts = -100000;
    c.max_counts = 100000;
    c.max_velocity_counts_per_s = 100000;  // 1000 counts per 10 ms
    c.following_error_window = 5000;
    c.sync_timeout = milliseconds(100);
    return c;
  }

  void send(const canopen::Message& m) { bus_.handle_frame(canopen::encode(m), now_, out_); }
  void sync() {
    now_ += milliseconds(10);
    send(canopen::SyncMessage{0});
  }
  // The messages the drive sent since the last call.
  std::vector<canopen::Message> replies() {
    std::vector<canopen::Message> r;
    for (const auto& f : out_) r.push_back(canopen::decode(f));
    out_.clear();
    return r;
  }
  template <typename T>
  std::vector<T> replies_of() {
    std::vector<T> r;
    for (const auto& m : replies())
      if (const T* t = std::get_if<T>(&m)) r.push_back(*t);
    return r;
  }
  void boot_and_start() {
    bus_.power_on(now_, out_);
    send(canopen::SdoRequest{5, canopen::SdoKind::download, canopen::od::modes_of_operation, 0, 8, 1});
    send(canopen::NmtMessage{canopen::NmtCommand::start, 0});
    out_.clear();
  }
  void command(std::uint16_t cw, std::int32_t target) {
    send(canopen::RpdoMessage{5, cw, target});
    sync();
  }
  SimDrive& drive() { return bus_.drives()[0]; }

  SimBus bus_;
  FrameOut out_;
  Clock::time_point now_ = Clock::time_point(std::chrono::seconds(100));
};

TEST_F(SimDriveHarness, BootsIntoPreOperationalAndAnnouncesIt) {
  bus_.power_on(now_, out_);
  const auto hb = replies_of<canopen::HeartbeatMessage>();
  ASSERT_EQ(hb.size(), 1u);
  EXPECT_EQ(hb[0].state, NmtState::boot_up);
  EXPECT_EQ(drive().nmt(), NmtState::pre_operational);
  EXPECT_EQ(drive().state(), State::switch_on_disabled);
  // No heartbeat until 0x1017 is written.
  now_ += milliseconds(500);
  bus_.tick(now_, out_);
  EXPECT_TRUE(replies().empty());
  send(canopen::SdoRequest{5, canopen::SdoKind::download, canopen::od::producer_heartbeat_time, 0, 20, 2});
  ASSERT_EQ(replies_of<canopen::SdoResponse>().size(), 1u);
  int beats = 0;
  for (int i = 0; i < 100; ++i) {
    now_ += milliseconds(1);
    bus_.tick(now_, out_);
    beats += static_cast<int>(replies_of<canopen::HeartbeatMessage>().size());
  }
  EXPECT_GE(beats, 4);
  EXPECT_LE(beats, 6);
}

TEST_F(SimDriveHarness, SdoServerAnswersAndRefuses) {
  bus_.power_on(now_, out_);
  out_.clear();
  send(canopen::SdoRequest{5, canopen::SdoKind::upload, canopen::od::device_type, 0, 0, 0});
  auto up = replies_of<canopen::SdoResponse>();
  ASSERT_EQ(up.size(), 1u);
  EXPECT_EQ(up[0].value & 0xFFFF, 402u);
  send(canopen::SdoRequest{5, canopen::SdoKind::download, canopen::od::modes_of_operation, 0, 1, 1});
  auto ab = replies_of<canopen::SdoAbort>();
  ASSERT_EQ(ab.size(), 1u) << "only cyclic synchronous position is simulated";
  EXPECT_EQ(ab[0].code, canopen::abort_code::value_range_exceeded);
  send(canopen::SdoRequest{5, canopen::SdoKind::download, canopen::od::producer_heartbeat_time, 0, 20, 4});
  ab = replies_of<canopen::SdoAbort>();
  ASSERT_EQ(ab.size(), 1u);
  EXPECT_EQ(ab[0].code, canopen::abort_code::length_mismatch);
  send(canopen::SdoRequest{5, canopen::SdoKind::download, canopen::od::position_actual_value, 0, 20, 4});
  EXPECT_EQ(replies_of<canopen::SdoAbort>().at(0).code, canopen::abort_code::read_only);
  send(canopen::SdoRequest{5, canopen::SdoKind::upload, 0x2000, 0, 0, 0});
  EXPECT_EQ(replies_of<canopen::SdoAbort>().at(0).code, canopen::abort_code::object_does_not_exist);
  send(canopen::SdoRequest{6, canopen::SdoKind::upload, canopen::od::device_type, 0, 0, 0});
  EXPECT_TRUE(replies().empty()) << "another node's SDO";
}

TEST_F(SimDriveHarness, WalksToOperationEnabledAndFollowsTargetAtItsSpeedLimit) {
  boot_and_start();
  command(cia402::cw::shutdown, 1000);
  EXPECT_EQ(drive().state(), State::ready_to_switch_on);
  command(cia402::cw::switch_on, 1000);
  EXPECT_EQ(drive().state(), State::switched_on);
  command(cia402::cw::enable_operation, 1000);
  EXPECT_EQ(drive().state(), State::operation_enabled);
  auto tpdo = replies_of<canopen::TpdoMessage>();
  ASSERT_EQ(tpdo.size(), 3u) << "one TPDO per SYNC";
  EXPECT_EQ(cia402::decode_statusword(tpdo.back().statusword), State::operation_enabled);
  command(cia402::cw::enable_operation, 3500);
  EXPECT_EQ(drive().position(), 2000) << "1000 counts per 10 ms";
  command(cia402::cw::enable_operation, 3500);
  command(cia402::cw::enable_operation, 3500);
  EXPECT_EQ(drive().position(), 3500);
  tpdo = replies_of<canopen::TpdoMessage>();
  EXPECT_EQ(tpdo.back().actual_position, 3500);
  EXPECT_TRUE(tpdo.back().statusword & cia402::sw::target_reached);
}

TEST_F(SimDriveHarness, TargetBeyondSoftwareLimitsIsClampedAndFlagged) {
  boot_and_start();
  command(cia402::cw::shutdown, 1000);
  command(cia402::cw::enable_operation, 1000);
  for (int i = 0; i < 120; ++i) command(cia402::cw::enable_operation, std::min(1000 + 1000 * (i + 1), 200000));
  EXPECT_EQ(drive().position(), 100000);
  EXPECT_TRUE(replies_of<canopen::TpdoMessage>().back().statusword & cia402::sw::internal_limit_active);
}

TEST_F(SimDriveHarness, FollowingErrorFaultsWithEmcyAndFaultResetRecovers) {
  boot_and_start();
  command(cia402::cw::shutdown, 1000);
  command(cia402::cw::enable_operation, 1000);
  out_.clear();
  command(cia402::cw::enable_operation, 90000);  // 89000 counts away, window 5000
  EXPECT_EQ(drive().state(), State::fault);
  auto emcy = replies_of<canopen::EmcyMessage>();
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(emcy[0].error_code, canopen::emcy_code::following_error);
  EXPECT_EQ(emcy[0].error_register & 0x01, 0x01);
  command(cia402::cw::enable_operation, 2000);
  EXPECT_EQ(drive().state(), State::fault) << "enable does nothing in fault";
  command(cia402::cw::fault_reset, 2000);
  EXPECT_EQ(drive().state(), State::switch_on_disabled);
  emcy = replies_of<canopen::EmcyMessage>();
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(emcy[0].error_code, canopen::emcy_code::no_error) << "EMCY error reset after the fault clears";
}

TEST_F(SimDriveHarness, NoSyncWhileEnabledFaultsTheDrive) {
  boot_and_start();
  command(cia402::cw::shutdown, 1000);
  command(cia402::cw::enable_operation, 1000);
  out_.clear();
  now_ += milliseconds(150);
  bus_.tick(now_, out_);
  EXPECT_EQ(drive().state(), State::fault);
  EXPECT_EQ(replies_of<canopen::EmcyMessage>().at(0).error_code, canopen::emcy_code::rpdo_timeout);
}

TEST_F(SimDriveHarness, WrongLengthRpdoGetsPdoLengthEmcy) {
  boot_and_start();
  ::can_frame f = canopen::encode(canopen::RpdoMessage{5, 0x0F, 0});
  f.len = 4;
  bus_.handle_frame(f, now_, out_);
  EXPECT_EQ(bus_.stats().malformed, 1u);
  EXPECT_EQ(replies_of<canopen::EmcyMessage>().at(0).error_code, canopen::emcy_code::pdo_length_error);
}

TEST_F(SimDriveHarness, NmtStopDisablesAndIgnoresPdos) {
  boot_and_start();
  command(cia402::cw::shutdown, 1000);
  command(cia402::cw::enable_operation, 1000);
  send(canopen::NmtMessage{canopen::NmtCommand::stop, 5});
  EXPECT_EQ(drive().nmt(), NmtState::stopped);
  EXPECT_EQ(drive().state(), State::switch_on_disabled);
  out_.clear();
  command(cia402::cw::shutdown, 1000);
  EXPECT_TRUE(replies().empty()) << "a stopped node sends no TPDO";
}

TEST_F(SimDriveHarness, SyncCounterGapsAreCounted) {
  boot_and_start();
  for (std::uint8_t c : {1, 2, 3, 5, 6}) {
    now_ += milliseconds(10);
    send(canopen::SyncMessage{c});
  }
  EXPECT_EQ(bus_.stats().syncs, 5u);
  EXPECT_EQ(bus_.stats().sync_counter_gaps, 1u);
  EXPECT_EQ(bus_.stats().max_sync_interval_ns, 10'000'000);
}

TEST_F(SimDriveHarness, SilentDriveNeitherSendsNorHears) {
  boot_and_start();
  drive().set_silent(true);
  command(cia402::cw::shutdown, 1000);
  EXPECT_TRUE(replies().empty());
  EXPECT_EQ(drive().state(), State::switch_on_disabled);
}

}  // namespace
}  // namespace grconv::can
