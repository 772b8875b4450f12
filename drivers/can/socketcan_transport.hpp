#pragma once
// The real bus: a Linux SocketCAN raw socket (PF_CAN, SOCK_RAW, CAN_RAW) bound to one interface by name, with
// receive filters, an error filter (bus-off, controller state), non-blocking I/O with poll, kernel receive
// timestamps, and optional CAN FD. Errors come back as CanError, never print-and-exit.
#include <optional>
#include <string>
#include <vector>

#include "drivers/can/frame_socket.hpp"
#include "drivers/can/transport.hpp"

namespace grconv::can {

struct SocketCanOptions {
  std::optional<std::vector<::can_filter>> filters;  // unset: the kernel default (everything)
  can_err_mask_t error_mask = kDefaultErrorMask;     // error classes delivered as error frames
  bool loopback = true;  // CAN_RAW_LOOPBACK: other sockets on this host (e.g. a simulated drive on vcan) see our frames
  bool receive_own = false;  // CAN_RAW_RECV_OWN_MSGS: we see our own frames
  bool fd_frames = false;    // CAN_RAW_FD_FRAMES: accept and send CAN FD frames (needs an FD-capable interface)
};

// True when this kernel can open a PF_CAN raw socket at all (false here: EAFNOSUPPORT).
bool socketcan_supported();

class SocketCanTransport final : public CanTransport {
 public:
  // Opens and binds a raw socket on `interface` ("can0", "vcan0"; "any" = every CAN interface).
  // Throws CanError: unsupported (no PF_CAN / no CAN FD in the kernel), no_such_interface, bad_argument, io.
  explicit SocketCanTransport(const std::string& interface, const SocketCanOptions& options = {});

  void send(const ::can_frame& frame, std::chrono::milliseconds timeout = std::chrono::milliseconds(20)) override;
  bool receive(::can_frame& frame, std::chrono::nanoseconds timeout, RxInfo* info = nullptr) override;
  void set_filters(std::span<const ::can_filter> filters) override;
  int poll_fd() const override { return socket_.fd(); }
  const std::string& name() const override { return socket_.name(); }
  const TransportStats& stats() const override { return stats_; }

  // CAN FD (options.fd_frames): a classic frame arrives as a canfd_frame with len ≤ 8 and flags 0.
  void send_fd(const ::canfd_frame& frame, std::chrono::milliseconds timeout = std::chrono::milliseconds(20));
  bool receive_fd(::canfd_frame& frame, std::chrono::nanoseconds timeout, RxInfo* info = nullptr);

  int interface_index() const { return ifindex_; }

 private:
  // One data frame (classic or FD) past the error-frame handling; `is_fd` says which it was.
  bool receive_any(::canfd_frame& frame, bool& is_fd, std::chrono::nanoseconds timeout, RxInfo* info);

  FrameSocket socket_;
  SocketCanOptions options_;
  TransportStats stats_;
  int ifindex_ = 0;
};

}  // namespace grconv::can
