#include "drivers/can/cia402_master.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "drivers/can/emcy.hpp"

namespace grconv::can {

using canopen::NmtCommand;
using canopen::NmtState;
using cia402::State;

namespace {

constexpr std::size_t kMaxEvents = 256;

template <typename T>
constexpr bool dependent_false = false;

}  // namespace

const char* to_string(MasterMode m) {
  switch (m) {
    case MasterMode::idle: return "idle";
    case MasterMode::configured: return "configured";
    case MasterMode::enabling: return "enabling";
    case MasterMode::running: return "running";
    case MasterMode::disabling: return "disabling";
    case MasterMode::stopped: return "stopped";
  }
  return "unknown";
}

Cia402Master::Cia402Master(CanTransport& bus, BusConfig config) : bus_(bus), config_(std::move(config)) {
  config_.validate("CAN bus configuration");
  index_of_node_.fill(-1);
  const double period_s = std::chrono::duration<double>(config_.sync_period).count();
  for (const NodeConfig& cfg : config_.nodes) {
    Node n;
    n.cfg = cfg;
    n.max_step_counts = std::max<std::int32_t>(
        1, static_cast<std::int32_t>(std::floor(cfg.velocity_to_counts_per_s(cfg.max_velocity) * period_s)));
    index_of_node_[cfg.node_id] = static_cast<std::int8_t>(nodes_.size());
    nodes_.push_back(std::move(n));
  }
  // Only what a master listens to: EMCY (and SYNC from elsewhere), TPDO1, SDO replies, heartbeats.
  const std::array<::can_filter, 4> filters{function_code_filter(canopen::cob::emcy),
                                            function_code_filter(canopen::cob::tpdo1),
                                            function_code_filter(canopen::cob::sdo_tx),
                                            function_code_filter(canopen::cob::heartbeat)};
  bus_.set_filters(filters);
}

Cia402Master::~Cia402Master() {
  try {
    shutdown();
  } catch (...) {
    // A destructor must not throw; the bus may already be gone.
  }
}

std::string Cia402Master::describe_node(const Node& n) const {
  return n.cfg.name + " (node " + std::to_string(n.cfg.node_id) + ")";
}

void Cia402Master::event(std::string text) {
  if (events_.size() >= kMaxEvents) events_.pop_front();
  events_.push_back(std::move(text));
}

std::vector<std::string> Cia402Master::drain_events() {
  std::lock_guard lk(mu_);
  std::vector<std::string> out(std::make_move_iterator(events_.begin()), std::make_move_iterator(events_.end()));
  events_.clear();
  return out;
}

void Cia402Master::safe_stop(CanErrorKind kind, const std::string& reason) {
  if (mode_ == MasterMode::stopped) return;  // the first reason is the one that matters
  mode_ = MasterMode::stopped;
  stop_kind_ = kind;
  stop_reason_ = reason;
  for (Node& n : nodes_) {
    n.desired_counts = n.status.actual_counts;
    n.target_counts = n.status.actual_counts;
  }
  event("safe stop: " + reason);
  cv_.notify_all();
}

void Cia402Master::handle_frame(const ::can_frame& frame, Clock::time_point arrival) {
  ++stats_.frames_received;
  canopen::Message msg;
  const canopen::DecodeResult r = canopen::try_decode(frame, msg);
  if (r.status != canopen::DecodeStatus::ok) {
    if (r.status == canopen::DecodeStatus::malformed) ++stats_.malformed_frames;
    else ++stats_.unknown_frames;
    return;
  }
  std::visit(
      [&](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, canopen::SyncMessage> || std::is_same_v<T, canopen::NmtMessage> ||
                      std::is_same_v<T, canopen::RpdoMessage> || std::is_same_v<T, canopen::SdoRequest>) {
          return;  // another master's traffic: not ours to act on
        } else {
          const int idx = index_of_node_[m.node];
          if (idx < 0) return;  // a node this master does not manage
          Node& n = nodes_[static_cast<std::size_t>(idx)];
          if constexpr (std::is_same_v<T, canopen::TpdoMessage>) {
            n.status.statusword = m.statusword;
            n.status.actual_counts = m.actual_position;
            n.status.position = n.cfg.to_si(m.actual_position);
            n.status.have_feedback = true;
            ++n.status.tpdo_count;
            n.tpdo_since_sync = true;
            const State before = n.status.state;
            n.status.state = cia402::decode_statusword(m.statusword);
            if (n.status.state != before)
              event(describe_node(n) + ": " + cia402::to_string(before) + " -> " + cia402::to_string(n.status.state));
            if (mode_ != MasterMode::running) {
              // Not under command: targets follow the drive so enabling never makes it jump.
              n.desired_counts = m.actual_position;
              n.target_counts = m.actual_position;
            } else if (n.status.state != State::operation_enabled) {
              std::string why = describe_node(n) + " left operation enabled: now " + cia402::to_string(n.status.state);
              if (n.status.emcy_count > 0)
                why += "; last EMCY " + canopen::describe(canopen::EmcyMessage{
                                            n.cfg.node_id, n.status.last_emcy_code, n.status.last_emcy_register, {}});
              safe_stop(CanErrorKind::drive_fault, why);
            }
          } else if constexpr (std::is_same_v<T, canopen::HeartbeatMessage>) {
            n.last_heartbeat = std::max(n.last_heartbeat, arrival);
            n.status.nmt = m.state;
            if (!n.status.heartbeat_alive && n.lost) event(describe_node(n) + ": heartbeat back");
            n.status.heartbeat_alive = true;
            n.lost = false;
            if (m.state == NmtState::boot_up) n.boot_seen = true;
            // While enabling, a stopped or pre-operational node is expected (safe stop NMT-stopped it): the cycle
            // starts it. Anything else not operational means the drive reset or was stopped by someone else.
            const bool restartable = mode_ == MasterMode::enabling && m.state != NmtState::boot_up;
            if (mode_ != MasterMode::idle && mode_ != MasterMode::stopped && m.state != NmtState::operational &&
                !restartable)
              safe_stop(CanErrorKind::drive_fault, describe_node(n) + " reported NMT " + canopen::to_string(m.state) +
                                                       " (reset or stopped behind the master's back)");
          } else if constexpr (std::is_same_v<T, canopen::EmcyMessage>) {
            n.status.last_emcy_code = m.error_code;
            n.status.last_emcy_register = m.error_register;
            ++n.status.emcy_count;
            event("EMCY " + n.cfg.name + " " + canopen::describe(m));
          } else if constexpr (std::is_same_v<T, canopen::SdoResponse>) {
            if (sdo_wait_.active && sdo_wait_.node == m.node && sdo_wait_.index == m.index &&
                sdo_wait_.subindex == m.subindex) {
              sdo_wait_.done = true;
              sdo_wait_.value = m.value;
            }
          } else if constexpr (std::is_same_v<T, canopen::SdoAbort>) {
            if (m.from_server && sdo_wait_.active && sdo_wait_.node == m.node && sdo_wait_.index == m.index &&
                sdo_wait_.subindex == m.subindex) {
              sdo_wait_.done = true;
              sdo_wait_.aborted = true;
              sdo_wait_.abort_code = m.code;
            }
          } else {
            static_assert(dependent_false<T>, "unhandled CANopen message");
          }
        }
      },
      msg);
}

bool Cia402Master::receive_and_handle(std::chrono::nanoseconds timeout, bool& broken) {
  ::can_frame f{};
  RxInfo info;
  bool got = false;
  try {
    got = bus_.receive(f, timeout, &info);
  } catch (const CanError& e) {
    std::lock_guard lk(mu_);
    if (e.kind() == CanErrorKind::malformed_frame) {
      ++stats_.malformed_frames;
      return true;  // something came: keep going
    }
    if (e.kind() == CanErrorKind::error_passive) {
      ++stats_.error_passive_events;
      event(e.what());
      return true;
    }
    if (e.kind() == CanErrorKind::peer_closed) bus_dead_ = true;
    if (mode_ == MasterMode::idle) throw;  // configure(): the caller gets the error
    safe_stop(e.kind(), e.what());
    broken = true;
    return false;
  }
  if (!got) return false;
  // Heartbeat ages count from when the frame reached the socket, so a late wake-up of this thread is not
  // mistaken for a silent drive.
  const Clock::time_point arrival = steady_arrival(info);
  std::lock_guard lk(mu_);
  handle_frame(f, arrival);
  return true;
}

template <typename Pred>
bool Cia402Master::pump_until(Clock::time_point deadline, Pred done) {
  for (;;) {
    {
      std::lock_guard lk(mu_);
      if (done()) return true;
    }
    const auto now = Clock::now();
    if (now >= deadline) return false;
    bool broken = false;
    receive_and_handle(deadline - now, broken);
    if (broken) return false;
  }
}

void Cia402Master::send_nmt(NmtCommand command, std::uint8_t node) {
  bus_.send(canopen::encode(canopen::NmtMessage{command, node}));
}

std::uint32_t Cia402Master::sdo(std::uint8_t node, canopen::SdoKind kind, std::uint16_t index, std::uint8_t sub,
                                std::uint32_t value, std::uint8_t size) {
  {
    std::lock_guard lk(mu_);
    sdo_wait_ = SdoWait{true, node, index, sub, false, false, 0, 0};
  }
  bus_.send(canopen::encode(canopen::SdoRequest{node, kind, index, sub, value, size}));
  const bool ok = pump_until(Clock::now() + config_.sdo_timeout, [this] { return sdo_wait_.done; });
  std::lock_guard lk(mu_);
  const SdoWait w = sdo_wait_;
  sdo_wait_.active = false;
  const Node& n = nodes_[static_cast<std::size_t>(index_of_node_[node])];
  char obj[16];
  std::snprintf(obj, sizeof obj, "0x%04X:%u", index, sub);
  if (!ok)
    throw CanError(CanErrorKind::timeout, describe_node(n) + ": no SDO reply for " + obj + " within " +
                                              std::to_string(config_.sdo_timeout.count()) + " ms");
  if (w.aborted) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%08X", w.abort_code);
    throw CanError(CanErrorKind::sdo_abort, describe_node(n) + " refused " +
                                                (kind == canopen::SdoKind::download ? "writing " : "reading ") + obj +
                                                ": " + code + " " + canopen::sdo_abort_text(w.abort_code));
  }
  return w.value;
}

void Cia402Master::configure() {
  stop_cycle_thread();
  {
    std::lock_guard lk(mu_);
    mode_ = MasterMode::idle;
    stop_reason_.clear();
    bus_dead_ = false;
    for (Node& n : nodes_) {
      n.boot_seen = false;
      n.lost = false;
      n.status = NodeStatus{};
    }
  }
  // 1. Reset communication of each managed node (not the whole bus) and wait for every boot-up.
  for (const Node& n : nodes_) send_nmt(NmtCommand::reset_communication, n.cfg.node_id);
  const auto all_booted = [this] {
    return std::all_of(nodes_.begin(), nodes_.end(), [](const Node& n) { return n.boot_seen; });
  };
  if (!pump_until(Clock::now() + config_.boot_timeout, all_booted)) {
    std::lock_guard lk(mu_);
    std::string missing;
    for (const Node& n : nodes_)
      if (!n.boot_seen) missing += (missing.empty() ? "" : ", ") + describe_node(n);
    throw CanError(CanErrorKind::timeout,
                   "no boot-up within " + std::to_string(config_.boot_timeout.count()) + " ms from " + missing);
  }
  // 2. Check each is a CiA 402 drive and set it up: cyclic synchronous position, following-error window,
  //    heartbeat producer time.
  for (const Node& n : nodes_) {
    const std::uint32_t device_type = sdo(n.cfg.node_id, canopen::SdoKind::upload, canopen::od::device_type, 0, 0, 0);
    if ((device_type & 0xFFFF) != 402) {
      char hex[16];
      std::snprintf(hex, sizeof hex, "0x%08X", device_type);
      throw CanError(CanErrorKind::config, describe_node(n) + " is not a CiA 402 drive (device type " + hex + ")");
    }
    sdo(n.cfg.node_id, canopen::SdoKind::download, canopen::od::modes_of_operation, 0,
        static_cast<std::uint8_t>(canopen::od::mode_cyclic_sync_position), 1);
    const std::int32_t window = n.cfg.velocity_to_counts_per_s(n.cfg.following_error_window);
    sdo(n.cfg.node_id, canopen::SdoKind::download, canopen::od::following_error_window, 0,
        static_cast<std::uint32_t>(window), 4);
    sdo(n.cfg.node_id, canopen::SdoKind::download, canopen::od::producer_heartbeat_time, 0,
        static_cast<std::uint32_t>(config_.heartbeat_period.count()), 2);
  }
  // 3. NMT start; every node must then say so in its heartbeat.
  for (const Node& n : nodes_) send_nmt(NmtCommand::start, n.cfg.node_id);
  const auto all_operational = [this] {
    return std::all_of(nodes_.begin(), nodes_.end(),
                       [](const Node& n) { return n.status.heartbeat_alive && n.status.nmt == NmtState::operational; });
  };
  const auto wait = config_.boot_timeout + config_.heartbeat_timeout;
  if (!pump_until(Clock::now() + wait, all_operational)) {
    std::lock_guard lk(mu_);
    std::string missing;
    for (const Node& n : nodes_)
      if (!(n.status.heartbeat_alive && n.status.nmt == NmtState::operational))
        missing += (missing.empty() ? "" : ", ") + describe_node(n) + " (" + canopen::to_string(n.status.nmt) + ")";
    throw CanError(CanErrorKind::timeout,
                   "no operational heartbeat within " + std::to_string(wait.count()) + " ms from " + missing);
  }
  {
    std::lock_guard lk(mu_);
    const auto now = Clock::now();
    for (Node& n : nodes_) {
      n.last_heartbeat = now;
      n.controlword = cia402::cw::shutdown;
    }
    mode_ = MasterMode::configured;
    event("configured " + std::to_string(nodes_.size()) + " drives on " + bus_.name());
  }
  start_cycle_thread();
}

void Cia402Master::wait_for_mode_change(MasterMode from, std::chrono::milliseconds timeout, const char* what) {
  std::unique_lock lk(mu_);
  if (!cv_.wait_for(lk, timeout, [&] { return mode_ != from; })) {
    std::string stuck;
    for (const Node& n : nodes_)
      stuck += (stuck.empty() ? "" : ", ") + describe_node(n) + ": " + cia402::to_string(n.status.state);
    const std::string msg = std::string(what) + " did not finish within " + std::to_string(timeout.count()) + " ms (" +
                            stuck + ")";
    safe_stop(CanErrorKind::timeout, msg);
    throw CanError(CanErrorKind::timeout, msg);
  }
  if (mode_ == MasterMode::stopped) throw CanError(stop_kind_, stop_reason_);
}

void Cia402Master::activate() {
  {
    std::lock_guard lk(mu_);
    if (mode_ == MasterMode::idle) throw CanError(CanErrorKind::bad_argument, "activate() before configure()");
    if (bus_dead_) throw CanError(stop_kind_, "the bus is gone: " + stop_reason_);
    if (mode_ == MasterMode::running) return;
    for (Node& n : nodes_) {
      if (!n.status.heartbeat_alive)
        throw CanError(CanErrorKind::heartbeat_lost, "cannot enable: no heartbeat from " + describe_node(n));
    }
    mode_ = MasterMode::enabling;
    stop_reason_.clear();
    event("enabling drives");
  }
  wait_for_mode_change(MasterMode::enabling, config_.enable_timeout, "enabling the drives");
}

void Cia402Master::deactivate() {
  {
    std::lock_guard lk(mu_);
    if (mode_ != MasterMode::running && mode_ != MasterMode::enabling) return;
    mode_ = MasterMode::disabling;
    event("disabling drives");
  }
  wait_for_mode_change(MasterMode::disabling, config_.enable_timeout, "disabling the drives");
}

void Cia402Master::shutdown() {
  if (!thread_.joinable()) return;  // never configured, or already shut down
  try {
    deactivate();
  } catch (const CanError&) {
    // Already in safe stop or the bus is gone: carry on tearing down.
  }
  stop_cycle_thread();
  bool dead = false;
  {
    std::lock_guard lk(mu_);
    dead = bus_dead_;
    mode_ = MasterMode::idle;
  }
  if (!dead) {
    for (const Node& n : nodes_) {
      try {
        send_nmt(NmtCommand::enter_pre_operational, n.cfg.node_id);
      } catch (const CanError&) {
        break;
      }
    }
  }
}

void Cia402Master::set_target(std::size_t index, double position) {
  std::lock_guard lk(mu_);
  if (mode_ == MasterMode::stopped) throw CanError(stop_kind_, "safe stop: " + stop_reason_);
  if (mode_ != MasterMode::running)
    throw CanError(CanErrorKind::bad_argument, std::string("targets refused: master is ") + to_string(mode_));
  if (index >= nodes_.size()) throw CanError(CanErrorKind::bad_argument, "no node at index " + std::to_string(index));
  Node& n = nodes_[index];
  if (!std::isfinite(position) || position < n.cfg.min || position > n.cfg.max)
    throw CanError(CanErrorKind::bad_argument, n.cfg.name + " target " + std::to_string(position) + " " + n.cfg.unit +
                                                   " outside [" + std::to_string(n.cfg.min) + ", " +
                                                   std::to_string(n.cfg.max) + "]");
  n.desired_counts = n.cfg.to_counts(position);
}

void Cia402Master::set_targets(std::span<const double> positions) {
  std::lock_guard lk(mu_);
  if (mode_ == MasterMode::stopped) throw CanError(stop_kind_, "safe stop: " + stop_reason_);
  if (mode_ != MasterMode::running)
    throw CanError(CanErrorKind::bad_argument, std::string("targets refused: master is ") + to_string(mode_));
  if (positions.size() != nodes_.size())
    throw CanError(CanErrorKind::bad_argument, "got " + std::to_string(positions.size()) + " targets for " +
                                                   std::to_string(nodes_.size()) + " nodes");
  for (std::size_t i = 0; i < nodes_.size(); ++i) {  // all checked before any is taken
    const NodeConfig& c = nodes_[i].cfg;
    const double p = positions[i];
    if (!std::isfinite(p) || p < c.min || p > c.max)
      throw CanError(CanErrorKind::bad_argument, c.name + " target " + std::to_string(p) + " " + c.unit + " outside [" +
                                                     std::to_string(c.min) + ", " + std::to_string(c.max) + "]");
  }
  for (std::size_t i = 0; i < nodes_.size(); ++i) nodes_[i].desired_counts = nodes_[i].cfg.to_counts(positions[i]);
}

void Cia402Master::snapshot(MasterSnapshot& out) const {
  std::lock_guard lk(mu_);
  out.mode = mode_;
  out.realtime = realtime_;
  out.stop_kind = stop_kind_;
  out.stop_reason = stop_reason_;
  out.stats = stats_;
  out.nodes.resize(nodes_.size());
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    out.nodes[i] = nodes_[i].status;
    out.nodes[i].target = nodes_[i].cfg.to_si(nodes_[i].target_counts);
  }
}

MasterSnapshot Cia402Master::snapshot() const {
  MasterSnapshot s;
  snapshot(s);
  return s;
}

bool Cia402Master::read_positions(std::span<double> out) const {
  std::lock_guard lk(mu_);
  if (out.size() != nodes_.size())
    throw CanError(CanErrorKind::bad_argument, "read_positions: " + std::to_string(out.size()) + " slots for " +
                                                   std::to_string(nodes_.size()) + " nodes");
  bool all = true;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    out[i] = nodes_[i].status.position;
    all = all && nodes_[i].status.have_feedback;
  }
  return all;
}

void Cia402Master::reset_stats() {
  std::lock_guard lk(mu_);
  stats_ = MasterStats{};
}

MasterMode Cia402Master::mode() const {
  std::lock_guard lk(mu_);
  return mode_;
}

void Cia402Master::start_cycle_thread() {
  running_ = true;
  thread_ = std::thread([this] { cycle_loop(); });
}

void Cia402Master::stop_cycle_thread() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

void Cia402Master::check_liveness(Clock::time_point now) {
  for (Node& n : nodes_) {
    if (n.lost || !n.status.heartbeat_alive) continue;
    if (now - n.last_heartbeat > config_.heartbeat_timeout) {
      n.lost = true;
      n.status.heartbeat_alive = false;
      const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now - n.last_heartbeat).count();
      const std::string why = describe_node(n) + ": no heartbeat for " + std::to_string(ms) + " ms (timeout " +
                              std::to_string(config_.heartbeat_timeout.count()) + " ms)";
      event(why);
      safe_stop(CanErrorKind::heartbeat_lost, why);
    }
  }
}

void Cia402Master::run_cycle(Clock::time_point now) {
  // Frames for this cycle, built under the lock and sent after it: RPDOs first, then SYNC, so every drive
  // applies its new target on this SYNC (synchronous RPDO) and answers with its TPDO.
  std::array<::can_frame, 2 * 128 + 1> tx;
  std::size_t count = 0;
  {
    std::lock_guard lk(mu_);
    check_liveness(now);
    if (stats_.syncs_sent > 0) {
      for (Node& n : nodes_) {
        if (!n.lost && n.status.nmt == NmtState::operational && !n.tpdo_since_sync) ++n.status.missed_tpdo;
        n.tpdo_since_sync = false;
      }
    }
    bool all_enabled = true;
    bool all_disabled = true;
    for (Node& n : nodes_) {
      const State s = n.status.state;
      all_enabled = all_enabled && n.status.have_feedback && s == State::operation_enabled;
      all_disabled = all_disabled && n.status.have_feedback &&
                     (s == State::ready_to_switch_on || s == State::switch_on_disabled);
    }
    if (mode_ == MasterMode::enabling && all_enabled) {
      mode_ = MasterMode::running;
      event("all drives in operation enabled");
      cv_.notify_all();
    } else if (mode_ == MasterMode::disabling && all_disabled) {
      mode_ = MasterMode::configured;
      event("all drives disabled");
      cv_.notify_all();
    }
    for (Node& n : nodes_) {
      if (n.lost) {
        // Tell a silent drive to stop, in case only its heartbeat failed: an NMT-stopped drive ignores PDOs.
        if (mode_ == MasterMode::stopped && n.status.nmt != NmtState::stopped) {
          tx[count++] = canopen::encode(canopen::NmtMessage{NmtCommand::stop, n.cfg.node_id});
          n.status.nmt = NmtState::stopped;
        }
        continue;
      }
      if (n.status.nmt != NmtState::operational) {
        if (mode_ == MasterMode::enabling)  // back from safe stop: restart the node the stop NMT-stopped
          tx[count++] = canopen::encode(canopen::NmtMessage{NmtCommand::start, n.cfg.node_id});
        continue;
      }
      const State s = n.status.state;
      switch (mode_) {
        case MasterMode::idle:
        case MasterMode::configured: n.controlword = cia402::cw::shutdown; break;
        case MasterMode::enabling: n.controlword = cia402::controlword_toward_enabled(s, n.controlword); break;
        case MasterMode::running: {
          n.controlword = cia402::cw::enable_operation;
          const std::int32_t step = std::clamp(n.desired_counts - n.target_counts, -n.max_step_counts,
                                               n.max_step_counts);
          n.target_counts += step;
          break;
        }
        case MasterMode::disabling:
          n.controlword = s == State::operation_enabled ? cia402::cw::switch_on : cia402::cw::shutdown;
          break;
        case MasterMode::stopped: n.controlword = cia402::controlword_for_stop(s); break;
      }
      if (mode_ != MasterMode::running) n.target_counts = n.status.actual_counts;
      tx[count++] = canopen::encode(canopen::RpdoMessage{n.cfg.node_id, n.controlword, n.target_counts});
    }
    sync_counter_ = static_cast<std::uint8_t>(sync_counter_ % 240 + 1);
    tx[count++] = canopen::encode(canopen::SyncMessage{sync_counter_});
  }
  for (std::size_t i = 0; i < count; ++i) {
    try {
      bus_.send(tx[i]);
    } catch (const CanError& e) {
      std::lock_guard lk(mu_);
      if (e.kind() == CanErrorKind::peer_closed) bus_dead_ = true;
      safe_stop(e.kind(), std::string("sending on ") + bus_.name() + ": " + e.what());
      return;
    }
  }
  std::lock_guard lk(mu_);
  ++stats_.syncs_sent;
}

void Cia402Master::cycle_loop() {
  // Best effort: a real-time priority keeps SYNC on time under load (needs CAP_SYS_NICE; ignored without).
  sched_param sp{};
  sp.sched_priority = 50;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  {
    std::lock_guard lk(mu_);
    realtime_ = rc == 0;
    if (rc != 0) event("cycle thread at normal priority (SCHED_FIFO refused): SYNC timing is best effort");
  }

  const auto period = std::chrono::duration_cast<Clock::duration>(config_.sync_period);
  auto next = Clock::now() + period;
  while (running_) {
    for (;;) {  // handle what arrives until this cycle's deadline
      const auto now = Clock::now();
      if (now >= next || !running_) break;
      bool broken = false;
      receive_and_handle(next - now, broken);
      if (broken) break;  // wait for the deadline, not in a tight loop on a failing socket
    }
    // Whatever is already queued is handled before liveness is judged (bounded: a flood cannot stall SYNC).
    for (int i = 0; i < 512; ++i) {
      bool broken = false;
      if (!receive_and_handle(std::chrono::nanoseconds(0), broken)) break;
    }
    {
      std::lock_guard lk(mu_);
      if (bus_dead_) break;
    }
    if (!running_) break;
    auto now = Clock::now();
    if (now < next) std::this_thread::sleep_until(next);  // after a receive error
    now = Clock::now();
    const std::int64_t late = std::chrono::duration_cast<std::chrono::nanoseconds>(now - next).count();
    run_cycle(now);
    {
      std::lock_guard lk(mu_);
      stats_.max_lateness_ns = std::max(stats_.max_lateness_ns, late);
      stats_.total_lateness_ns += late;
      if (now - next > period) {
        ++stats_.overruns;
        next = now + period;  // re-anchor instead of bursting SYNCs to catch up
      } else {
        next += period;
      }
    }
  }
  running_ = false;
  std::lock_guard lk(mu_);
  cv_.notify_all();
}

}  // namespace grconv::can
