#pragma once
// The CANopen master for a bus of CiA 402 drives in cyclic synchronous position mode (one per joint plus the
// gripper). configure(): NMT reset communication → boot-up from every node → SDO (device type is 402, mode 8,
// heartbeat producer time, following-error window) → NMT start; from then on a cycle thread sends RPDO1
// (control word + target) to each drive and a SYNC every period, reads TPDO1 (status word + actual position),
// consumes heartbeats and EMCYs. activate() walks every drive to operation enabled (fault reset included).
// Any lost heartbeat, drive fault, drive leaving operation enabled, bus-off or dead bus puts the master in
// safe stop: it stops taking targets, quick-stops every drive it can still reach, and says why.
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "drivers/can/bus_config.hpp"
#include "drivers/can/can_error.hpp"
#include "drivers/can/canopen.hpp"
#include "drivers/can/cia402.hpp"
#include "drivers/can/pi_mutex.hpp"
#include "drivers/can/transport.hpp"

namespace grconv::can {

enum class MasterMode : std::uint8_t {
  idle,        // nothing on the bus yet
  configured,  // drives operational (NMT), SYNC running, power stages disabled
  enabling,    // walking drives to operation enabled
  running,     // all drives enabled; targets accepted
  disabling,   // walking drives back to ready to switch on
  stopped,     // safe stop: see MasterSnapshot::stop_reason
};
const char* to_string(MasterMode m);

struct NodeStatus {
  cia402::State state = cia402::State::unknown;
  canopen::NmtState nmt = canopen::NmtState::boot_up;  // from the last heartbeat
  bool heartbeat_alive = false;
  std::uint16_t statusword = 0;
  std::int32_t actual_counts = 0;
  double position = 0;  // SI, from the last TPDO
  double target = 0;    // SI, last target sent
  bool have_feedback = false;
  std::uint16_t last_emcy_code = 0;
  std::uint8_t last_emcy_register = 0;
  unsigned long emcy_count = 0;
  unsigned long tpdo_count = 0;
  unsigned long missed_tpdo = 0;  // SYNC cycles with no TPDO from this node before the next SYNC
};

struct MasterStats {
  unsigned long syncs_sent = 0;
  unsigned long overruns = 0;        // cycles that started more than one period late (then re-anchored)
  std::int64_t max_lateness_ns = 0;  // SYNC send time − its deadline, worst case
  std::int64_t total_lateness_ns = 0;
  unsigned long malformed_frames = 0;
  unsigned long unknown_frames = 0;
  unsigned long error_passive_events = 0;
  unsigned long frames_received = 0;
};

struct MasterSnapshot {
  MasterMode mode = MasterMode::idle;
  // The cycle thread got SCHED_FIFO. Without it (no CAP_SYS_NICE or rtprio limit) it competes with every other
  // thread of the machine and SYNC timing is best effort only: a few ms of load delay it by tens of ms.
  bool realtime = false;
  CanErrorKind stop_kind = CanErrorKind::io;  // valid in stopped
  std::string stop_reason;                    // empty unless stopped
  std::vector<NodeStatus> nodes;              // config order
  MasterStats stats;
};

class Cia402Master {
 public:
  using Clock = std::chrono::steady_clock;

  // Keeps a reference to `bus`; it must outlive the master. Sets the bus's receive filters.
  Cia402Master(CanTransport& bus, BusConfig config);
  ~Cia402Master();
  Cia402Master(const Cia402Master&) = delete;
  Cia402Master& operator=(const Cia402Master&) = delete;

  // Throws CanError: timeout (no boot-up / no SDO reply / no operational heartbeat, naming the nodes),
  // sdo_abort, config (a node is not a CiA 402 drive), or whatever the bus throws.
  void configure();
  // All drives to operation enabled (fault reset where needed), targets start at the actual positions.
  // Also the way out of safe stop once every heartbeat is back. Throws CanError(timeout) naming stuck drives.
  void activate();
  // Drives back to ready to switch on (power stage off); the bus stays configured.
  void deactivate();
  // Stops the cycle thread and sends NMT enter pre-operational to every node. Idempotent.
  void shutdown();

  // Targets in SI units, config order. Refused (CanError, nothing changes) unless running; a value outside
  // the node's [min, max] or non-finite is bad_argument; in safe stop the error kind is the stop's kind.
  // The cycle thread steps each drive's target toward it no faster than max_velocity.
  void set_targets(std::span<const double> positions);
  void set_target(std::size_t index, double position);

  // Copies the current state into `out` (reuses its storage: no allocation once sized).
  void snapshot(MasterSnapshot& out) const;
  MasterSnapshot snapshot() const;
  // Actual positions (SI, config order) into `out`; false until every node has reported once.
  bool read_positions(std::span<double> out) const;
  MasterMode mode() const;
  // Starts a new measurement window: MasterStats back to zero (node counters keep counting).
  void reset_stats();

  // Human-readable events since the last call (EMCY, state changes, heartbeat loss), oldest first.
  std::vector<std::string> drain_events();

  const BusConfig& config() const { return config_; }

 private:
  struct Node {
    NodeConfig cfg;
    NodeStatus status;
    Clock::time_point last_heartbeat{};
    std::int32_t desired_counts = 0;   // where the user wants it
    std::int32_t target_counts = 0;    // what was last sent (rate-limited toward desired)
    std::int32_t max_step_counts = 1;  // per SYNC period
    std::uint16_t controlword = 0;
    bool tpdo_since_sync = false;
    bool lost = false;
    bool boot_seen = false;
  };
  struct SdoWait {
    bool active = false;
    std::uint8_t node = 0;
    std::uint16_t index = 0;
    std::uint8_t subindex = 0;
    bool done = false;
    bool aborted = false;
    std::uint32_t value = 0;
    std::uint32_t abort_code = 0;
  };

  // `arrival`: when the frame reached the socket (from its kernel timestamp), not when it is handled.
  void handle_frame(const ::can_frame& frame, Clock::time_point arrival);  // caller holds mu_
  // Receives one frame (up to `timeout`) and handles it; false if none came. Receive errors are handled here.
  // `broken` is set when the bus failed in a way that makes waiting for the deadline the only sane move.
  bool receive_and_handle(std::chrono::nanoseconds timeout, bool& broken);
  // Receives and handles frames until `done()` (checked under mu_) or the deadline; false on timeout.
  template <typename Pred>
  bool pump_until(Clock::time_point deadline, Pred done);
  std::uint32_t sdo(std::uint8_t node, canopen::SdoKind kind, std::uint16_t index, std::uint8_t sub,
                    std::uint32_t value, std::uint8_t size);
  void send_nmt(canopen::NmtCommand command, std::uint8_t node);
  void start_cycle_thread();
  void stop_cycle_thread();
  void cycle_loop();
  void run_cycle(Clock::time_point now);                         // builds and sends RPDOs + SYNC
  void check_liveness(Clock::time_point now);                    // caller holds mu_
  void safe_stop(CanErrorKind kind, const std::string& reason);  // caller holds mu_
  void event(std::string text);                                  // caller holds mu_
  void wait_for_mode_change(MasterMode from, std::chrono::milliseconds timeout, const char* what);
  std::string describe_node(const Node& n) const;

  CanTransport& bus_;
  const BusConfig config_;
  std::vector<Node> nodes_;
  std::array<std::int8_t, 128> index_of_node_{};  // node id → index in nodes_, -1 if not ours

  mutable PiMutex mu_;
  std::condition_variable_any cv_;
  MasterMode mode_ = MasterMode::idle;
  CanErrorKind stop_kind_ = CanErrorKind::io;
  std::string stop_reason_;
  MasterStats stats_;
  SdoWait sdo_wait_;
  std::deque<std::string> events_;
  std::uint8_t sync_counter_ = 0;
  bool bus_dead_ = false;  // peer closed: nothing more can be sent or received

  std::thread thread_;
  std::atomic<bool> running_{false};
  bool realtime_ = false;  // under mu_
};

}  // namespace grconv::can
