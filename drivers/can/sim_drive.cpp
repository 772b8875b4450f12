#include "drivers/can/sim_drive.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "drivers/can/emcy.hpp"

namespace grconv::can {

using canopen::NmtCommand;
using canopen::NmtState;
using cia402::State;

namespace {

constexpr std::uint32_t kDeviceTypeServo402 = 0x00020192;  // CiA 402, servo drive

// Error register (0x1001) for an EMCY code: generic always, plus the class bit.
std::uint8_t error_register_for(std::uint16_t code) {
  if (code == 0) return 0;
  std::uint8_t r = 0x01;
  switch (code >> 12) {
    case 0x2: r |= 0x02; break;
    case 0x3: r |= 0x04; break;
    case 0x4: r |= 0x08; break;
    case 0x8: r |= (code >> 8) == 0x81 || (code >> 8) == 0x82 ? 0x10 : 0x20; break;
    case 0xF: r |= 0x80; break;
    default: break;
  }
  return r;
}

}  // namespace

std::vector<SimDriveConfig> sim_drives_from(const BusConfig& config) {
  std::vector<SimDriveConfig> out;
  const auto period = std::chrono::duration_cast<std::chrono::milliseconds>(config.sync_period);
  for (const NodeConfig& n : config.nodes) {
    SimDriveConfig d;
    d.node_id = n.node_id;
    d.initial_counts = n.to_counts(std::clamp(0.0, n.min, n.max));
    const std::int32_t a = n.to_counts(n.min), b = n.to_counts(n.max);  // direction -1 swaps them
    d.min_counts = std::min(a, b);
    d.max_counts = std::max(a, b);
    // Headroom over the master's rate limit so SYNC jitter does not turn into lag.
    d.max_velocity_counts_per_s = 1.5 * n.velocity_to_counts_per_s(n.max_velocity);
    d.following_error_window = static_cast<std::uint32_t>(n.velocity_to_counts_per_s(n.following_error_window));
    d.sync_timeout = std::max(std::chrono::milliseconds(200), 20 * period);
    out.push_back(d);
  }
  return out;
}

SimDrive::SimDrive(const SimDriveConfig& config)
    : cfg_(config), following_window_(config.following_error_window), position_(config.initial_counts) {
  target_ = pending_target_ = position_;
}

void SimDrive::emit(const ::can_frame& f, FrameOut& out) {
  if (!silent_) out.push_back(f);
}

void SimDrive::power_on(Clock::time_point now, FrameOut& out) {
  state_ = State::switch_on_disabled;  // automatic transitions 0 and 1 after self-test
  reset_communication(now, out);
}

void SimDrive::reset_communication(Clock::time_point now, FrameOut& out) {
  heartbeat_ms_ = 0;  // 0x1017 back to its default: no heartbeat until the master asks for one
  if (state_ == State::operation_enabled || state_ == State::quick_stop_active) state_ = State::switch_on_disabled;
  nmt_ = NmtState::boot_up;
  emit(canopen::encode(canopen::HeartbeatMessage{cfg_.node_id, NmtState::boot_up}), out);
  nmt_ = NmtState::pre_operational;
  next_heartbeat_ = now;
}

std::uint16_t SimDrive::statusword() const {
  std::uint16_t s = cia402::statusword_for(state_) | cia402::sw::remote;
  if (state_ == State::operation_enabled && std::abs(static_cast<long long>(target_) - position_) <= 1)
    s |= cia402::sw::target_reached;
  if (limit_active_) s |= cia402::sw::internal_limit_active;
  if (following_error_) s |= cia402::sw::following_error;
  return s;
}

void SimDrive::enter_fault(std::uint16_t code, FrameOut& out) {
  if (state_ == State::fault) return;
  state_ = State::fault;  // fault reaction (stop the motor) takes no time in simulation
  fault_code_ = code;
  std::array<std::uint8_t, 5> manufacturer{};
  manufacturer[0] = static_cast<std::uint8_t>(position_);
  manufacturer[1] = static_cast<std::uint8_t>(position_ >> 8);
  manufacturer[2] = static_cast<std::uint8_t>(position_ >> 16);
  manufacturer[3] = static_cast<std::uint8_t>(position_ >> 24);
  ++emcys_;
  emit(canopen::encode(canopen::EmcyMessage{cfg_.node_id, code, error_register_for(code), manufacturer}), out);
}

void SimDrive::inject_fault(std::uint16_t emcy_code, FrameOut& out) { enter_fault(emcy_code, out); }

void SimDrive::pdo_length_error(Clock::time_point, FrameOut& out) {
  if (nmt_ != NmtState::operational) return;
  ++emcys_;
  emit(canopen::encode(canopen::EmcyMessage{cfg_.node_id,
                                            canopen::emcy_code::pdo_length_error,
                                            error_register_for(canopen::emcy_code::pdo_length_error),
                                            {}}),
       out);
}

void SimDrive::on_nmt(NmtCommand c, Clock::time_point now, FrameOut& out) {
  switch (c) {
    case NmtCommand::start:
      if (nmt_ == NmtState::pre_operational || nmt_ == NmtState::stopped) {
        nmt_ = NmtState::operational;
        last_sync_ = now;  // the SYNC watchdog starts from here
      }
      break;
    case NmtCommand::stop:
    case NmtCommand::enter_pre_operational:
      // Losing the PDO connection while enabled disables the power stage (abort connection option 0x6007).
      if (state_ == State::operation_enabled || state_ == State::quick_stop_active) state_ = State::switch_on_disabled;
      nmt_ = c == NmtCommand::stop ? NmtState::stopped : NmtState::pre_operational;
      break;
    case NmtCommand::reset_node:
      state_ = State::switch_on_disabled;
      fault_code_ = 0;
      following_error_ = false;
      mode_ = 0;
      following_window_ = cfg_.following_error_window;
      controlword_ = pending_controlword_ = previous_controlword_ = 0;
      pending_ = false;
      reset_communication(now, out);
      break;
    case NmtCommand::reset_communication: reset_communication(now, out); break;
  }
}

void SimDrive::on_sdo(const canopen::SdoRequest& r, FrameOut& out) {
  if (nmt_ != NmtState::pre_operational && nmt_ != NmtState::operational) return;
  const auto abort = [&](std::uint32_t code) {
    emit(canopen::encode(canopen::SdoAbort{cfg_.node_id, true, r.index, r.subindex, code}), out);
  };
  const auto upload = [&](std::uint32_t value, std::uint8_t size) {
    emit(canopen::encode(
             canopen::SdoResponse{cfg_.node_id, canopen::SdoKind::upload, r.index, r.subindex, value, size}),
         out);
  };
  const auto confirm = [&] {
    emit(canopen::encode(canopen::SdoResponse{cfg_.node_id, canopen::SdoKind::download, r.index, r.subindex, 0, 0}),
         out);
  };
  namespace od = canopen::od;
  if (r.subindex != 0) return abort(0x06090011);  // every object here is a plain variable
  if (r.kind == canopen::SdoKind::upload) {
    switch (r.index) {
      case od::device_type: return upload(kDeviceTypeServo402, 4);
      case od::producer_heartbeat_time: return upload(heartbeat_ms_, 2);
      case od::controlword: return upload(controlword_, 2);
      case od::statusword: return upload(statusword(), 2);
      case od::modes_of_operation:
      case od::modes_of_operation_display: return upload(static_cast<std::uint8_t>(mode_), 1);
      case od::position_actual_value: return upload(static_cast<std::uint32_t>(position_), 4);
      case od::following_error_window: return upload(following_window_, 4);
      case od::target_position: return upload(static_cast<std::uint32_t>(target_), 4);
      default: return abort(canopen::abort_code::object_does_not_exist);
    }
  }
  const auto sized = [&](std::uint8_t size) {
    if (r.size == size) return true;
    abort(canopen::abort_code::length_mismatch);
    return false;
  };
  switch (r.index) {
    case od::producer_heartbeat_time:
      if (!sized(2)) return;
      heartbeat_ms_ = static_cast<std::uint16_t>(r.value);
      return confirm();
    case od::modes_of_operation:
      if (!sized(1)) return;
      if (static_cast<std::int8_t>(r.value) != od::mode_cyclic_sync_position)
        return abort(canopen::abort_code::value_range_exceeded);  // only CSP is simulated
      mode_ = static_cast<std::int8_t>(r.value);
      return confirm();
    case od::following_error_window:
      if (!sized(4)) return;
      following_window_ = r.value;
      return confirm();
    case od::controlword:
      if (!sized(2)) return;
      pending_controlword_ = static_cast<std::uint16_t>(r.value);
      pending_ = true;
      return confirm();
    case od::target_position:
      if (!sized(4)) return;
      pending_target_ = static_cast<std::int32_t>(r.value);
      pending_ = true;
      return confirm();
    case od::device_type:
    case od::statusword:
    case od::modes_of_operation_display:
    case od::position_actual_value: return abort(canopen::abort_code::read_only);
    default: return abort(canopen::abort_code::object_does_not_exist);
  }
}

void SimDrive::on_sync(Clock::time_point now, FrameOut& out) {
  if (nmt_ != NmtState::operational) return;
  const double dt = std::clamp(std::chrono::duration<double>(now - last_sync_).count(), 0.0, 0.1);
  last_sync_ = now;
  if (pending_) {  // synchronous RPDO: what arrived since the last SYNC takes effect now
    controlword_ = pending_controlword_;
    const State before = state_;
    state_ = cia402::transition(state_, cia402::decode_controlword(controlword_, previous_controlword_));
    previous_controlword_ = controlword_;
    if (before == State::fault && state_ != State::fault) {
      fault_code_ = 0;
      following_error_ = false;
      ++emcys_;
      emit(canopen::encode(canopen::EmcyMessage{cfg_.node_id, canopen::emcy_code::no_error, 0, {}}), out);
    }
    target_ = pending_target_;
    pending_ = false;
  }
  if (state_ == State::operation_enabled && mode_ == canopen::od::mode_cyclic_sync_position) {
    limit_active_ = target_ < cfg_.min_counts || target_ > cfg_.max_counts;
    const std::int64_t goal = std::clamp(target_, cfg_.min_counts, cfg_.max_counts);
    if (!stuck_) {
      const double max_step = cfg_.max_velocity_counts_per_s * dt;
      const double step = std::clamp(static_cast<double>(goal - position_), -max_step, max_step);
      position_ += static_cast<std::int32_t>(std::lround(step));
    }
    following_error_ = std::llabs(goal - position_) > static_cast<long long>(following_window_);
    if (following_error_) enter_fault(canopen::emcy_code::following_error, out);
  }
  ++tpdos_;
  emit(canopen::encode(canopen::TpdoMessage{cfg_.node_id, statusword(), position_}), out);
}

void SimDrive::handle(const canopen::Message& m, Clock::time_point now, FrameOut& out) {
  if (const auto* nmt = std::get_if<canopen::NmtMessage>(&m)) {
    if (nmt->node == 0 || nmt->node == cfg_.node_id) on_nmt(nmt->command, now, out);
  } else if (std::holds_alternative<canopen::SyncMessage>(m)) {
    on_sync(now, out);
  } else if (const auto* rpdo = std::get_if<canopen::RpdoMessage>(&m)) {
    if (rpdo->node == cfg_.node_id && nmt_ == NmtState::operational) {
      pending_controlword_ = rpdo->controlword;
      pending_target_ = rpdo->target_position;
      pending_ = true;
      ++rpdos_;
    }
  } else if (const auto* sdo = std::get_if<canopen::SdoRequest>(&m)) {
    if (sdo->node == cfg_.node_id) on_sdo(*sdo, out);
  }
  // TPDOs, heartbeats, EMCYs and SDO replies of other nodes: not for us.
}

void SimDrive::tick(Clock::time_point now, FrameOut& out) {
  if (heartbeat_ms_ > 0 && now >= next_heartbeat_) {
    emit(canopen::encode(canopen::HeartbeatMessage{cfg_.node_id, nmt_}), out);
    const auto period = std::chrono::milliseconds(heartbeat_ms_);
    next_heartbeat_ += period;
    if (next_heartbeat_ <= now) next_heartbeat_ = now + period;
  }
  if (nmt_ == NmtState::operational && state_ == State::operation_enabled && now - last_sync_ > cfg_.sync_timeout)
    enter_fault(canopen::emcy_code::rpdo_timeout, out);  // the master went away: stop on our own
}

SimBus::SimBus(const std::vector<SimDriveConfig>& drives) {
  drives_.reserve(drives.size());
  for (const SimDriveConfig& d : drives) drives_.emplace_back(d);
}

SimDrive* SimBus::find(std::uint8_t node_id) {
  for (SimDrive& d : drives_)
    if (d.node_id() == node_id) return &d;
  return nullptr;
}

void SimBus::power_on(Clock::time_point now, FrameOut& out) {
  for (SimDrive& d : drives_) d.power_on(now, out);
}

void SimBus::handle_frame(const ::can_frame& f, Clock::time_point now, FrameOut& out) {
  ++stats_.frames;
  canopen::Message m;
  const canopen::DecodeResult r = canopen::try_decode(f, m);
  if (r.status != canopen::DecodeStatus::ok) {
    if (r.status == canopen::DecodeStatus::unknown_cob_id) {
      ++stats_.unknown;
      return;
    }
    ++stats_.malformed;
    const canid_t id = f.can_id & CAN_SFF_MASK;
    if (!is_extended(f) && (id & 0x780) == canopen::cob::rpdo1) {
      if (SimDrive* d = find(static_cast<std::uint8_t>(id & 0x7F)); d && !d->silent()) d->pdo_length_error(now, out);
    }
    return;
  }
  if (const auto* sync = std::get_if<canopen::SyncMessage>(&m)) {
    ++stats_.syncs;
    if (stats_.syncs > 1) {
      const std::int64_t gap = std::chrono::duration_cast<std::chrono::nanoseconds>(now - last_sync_).count();
      stats_.max_sync_interval_ns = std::max(stats_.max_sync_interval_ns, gap);
      stats_.min_sync_interval_ns = stats_.syncs == 2 ? gap : std::min(stats_.min_sync_interval_ns, gap);
      if (sync->counter != 0 && last_counter_ != 0 && sync->counter != last_counter_ % 240 + 1)
        ++stats_.sync_counter_gaps;
    }
    last_counter_ = sync->counter;
    last_sync_ = now;
  }
  for (SimDrive& d : drives_) {
    if (!d.silent()) d.handle(m, now, out);  // a silent drive is cut off both ways
  }
}

void SimBus::reset_stats() {
  stats_ = SimBusStats{};
  last_counter_ = 0;
}

void SimBus::tick(Clock::time_point now, FrameOut& out) {
  for (SimDrive& d : drives_) d.tick(now, out);
}

}  // namespace grconv::can
