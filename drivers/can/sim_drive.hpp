#pragma once
// Simulated CiA 402 drives on one bus, speaking the same protocol as real ones: boot-up, NMT, expedited SDO
// server (0x1000, 0x1017, 0x6040/41, 0x6060/61, 0x6064, 0x6065, 0x607A), synchronous RPDO1/TPDO1, heartbeat
// producer, EMCY, the device side of the CiA 402 state machine and a motor that follows its target at its
// speed limit. Faults: following error (0x8611), no SYNC while enabled (0x8250), PDO length error (0x8210), or
// injected. Used by grconv-can-drive-sim (its own process) and by unit tests.
#include <chrono>
#include <cstdint>
#include <vector>

#include "drivers/can/bus_config.hpp"
#include "drivers/can/canopen.hpp"
#include "drivers/can/cia402.hpp"

namespace grconv::can {

struct SimDriveConfig {
  std::uint8_t node_id = 1;
  std::int32_t initial_counts = 0;
  std::int32_t min_counts = -2'000'000'000, max_counts = 2'000'000'000;  // software limits: targets clamp (bit 11)
  double max_velocity_counts_per_s = 1e6;
  std::uint32_t following_error_window = 100'000;  // 0x6065 default; the master writes its own
  std::chrono::milliseconds sync_timeout{100};     // no SYNC this long in operation enabled → fault 0x8250
};
// One drive per node of a bus configuration, starting at position 0 (SI) clamped into its limits.
std::vector<SimDriveConfig> sim_drives_from(const BusConfig& config);

// Where a simulated drive puts the frames it transmits; reserved once, so steady state does not allocate.
using FrameOut = std::vector<::can_frame>;

class SimDrive {
 public:
  using Clock = std::chrono::steady_clock;
  explicit SimDrive(const SimDriveConfig& config);

  void power_on(Clock::time_point now, FrameOut& out);  // boot-up, then pre-operational
  void handle(const canopen::Message& m, Clock::time_point now, FrameOut& out);
  void tick(Clock::time_point now, FrameOut& out);              // heartbeat producer, SYNC watchdog
  void pdo_length_error(Clock::time_point now, FrameOut& out);  // an RPDO for us had the wrong DLC

  // Fault injection.
  void inject_fault(std::uint16_t emcy_code, FrameOut& out);
  void set_silent(bool silent) { silent_ = silent; }  // transmits nothing (a cut cable, a dead node)
  void set_stuck(bool stuck) { stuck_ = stuck; }      // motor does not move (drives a following error)

  std::uint8_t node_id() const { return cfg_.node_id; }
  cia402::State state() const { return state_; }
  canopen::NmtState nmt() const { return nmt_; }
  std::int32_t position() const { return position_; }
  std::int32_t target() const { return target_; }
  bool silent() const { return silent_; }
  unsigned long rpdos() const { return rpdos_; }
  unsigned long tpdos() const { return tpdos_; }
  unsigned long emcys() const { return emcys_; }
  std::uint16_t heartbeat_period_ms() const { return heartbeat_ms_; }

 private:
  void on_sync(Clock::time_point now, FrameOut& out);
  void on_nmt(canopen::NmtCommand c, Clock::time_point now, FrameOut& out);
  void on_sdo(const canopen::SdoRequest& r, FrameOut& out);
  void enter_fault(std::uint16_t code, FrameOut& out);
  void emit(const ::can_frame& f, FrameOut& out);
  std::uint16_t statusword() const;
  void reset_communication(Clock::time_point now, FrameOut& out);

  SimDriveConfig cfg_;
  canopen::NmtState nmt_ = canopen::NmtState::boot_up;
  cia402::State state_ = cia402::State::not_ready_to_switch_on;
  std::int8_t mode_ = 0;  // 0x6060
  std::uint16_t heartbeat_ms_ = 0;
  std::uint32_t following_window_;
  std::uint16_t controlword_ = 0, pending_controlword_ = 0, previous_controlword_ = 0;
  std::int32_t target_ = 0, pending_target_ = 0;
  bool pending_ = false;
  std::int32_t position_ = 0;
  bool limit_active_ = false;
  bool following_error_ = false;
  std::uint16_t fault_code_ = 0;
  Clock::time_point last_sync_{};
  Clock::time_point next_heartbeat_{};
  bool silent_ = false;
  bool stuck_ = false;
  unsigned long rpdos_ = 0, tpdos_ = 0, emcys_ = 0;
};

struct SimBusStats {
  unsigned long frames = 0;
  unsigned long syncs = 0;
  unsigned long sync_counter_gaps = 0;    // SYNC counters that skipped a value: a lost SYNC cycle
  std::int64_t max_sync_interval_ns = 0;  // worst gap between consecutive SYNCs
  std::int64_t min_sync_interval_ns = 0;
  unsigned long malformed = 0;
  unsigned long unknown = 0;
};

class SimBus {
 public:
  using Clock = std::chrono::steady_clock;
  explicit SimBus(const std::vector<SimDriveConfig>& drives);

  void power_on(Clock::time_point now, FrameOut& out);
  void handle_frame(const ::can_frame& f, Clock::time_point now, FrameOut& out);
  void tick(Clock::time_point now, FrameOut& out);

  SimDrive* find(std::uint8_t node_id);
  std::vector<SimDrive>& drives() { return drives_; }
  const SimBusStats& stats() const { return stats_; }
  void reset_stats();  // counters to zero; the SYNC history restarts

 private:
  std::vector<SimDrive> drives_;
  SimBusStats stats_;
  std::uint8_t last_counter_ = 0;
  Clock::time_point last_sync_{};
};

}  // namespace grconv::can
