#pragma once
// The test and simulation bus: AF_UNIX SOCK_SEQPACKET carrying exactly Linux's 16-byte `struct can_frame`, one
// frame per message (boundaries kept), with the same poll semantics, timestamps, filters and error-frame handling
// as SocketCAN. Runs on any kernel, so the CANopen master and the simulated drives (in their own process) talk
// through real sockets here. It is point-to-point: one master end, one drives end.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "drivers/can/frame_socket.hpp"
#include "drivers/can/transport.hpp"

namespace grconv::can {

class SeqpacketTransport final : public CanTransport {
 public:
  // Adopts one end of a connected SOCK_SEQPACKET socket.
  SeqpacketTransport(int fd, std::string name);

  // A connected pair of raw fds (close-on-exec): give one to SeqpacketTransport, pass the other to a child.
  static std::array<int, 2> make_socketpair();
  // Connects to a listening simulated bus: a filesystem path or "@name" for the abstract namespace.
  static std::unique_ptr<SeqpacketTransport> connect(const std::string& address);

  void send(const ::can_frame& frame, std::chrono::milliseconds timeout = std::chrono::milliseconds(20)) override;
  bool receive(::can_frame& frame, std::chrono::nanoseconds timeout, RxInfo* info = nullptr) override;
  void set_filters(std::span<const ::can_filter> filters) override;
  int poll_fd() const override { return socket_.fd(); }
  const std::string& name() const override { return socket_.name(); }
  const TransportStats& stats() const override { return stats_; }

  // Sends an error frame (CAN_ERR_FLAG), as a CAN controller would report it: the simulated bus uses this to
  // inject bus-off and error-passive into the master.
  void send_error_frame(const ::can_frame& error_frame);

  // Raw bytes as one message, bypassing frame validation (tests of the receiver's malformed-frame handling).
  void send_raw(const void* data, std::size_t size);

 private:
  FrameSocket socket_;
  std::vector<::can_filter> filters_;
  TransportStats stats_;
};

// A listening simulated bus (the drive simulator's side of `connect`): accepts one master at a time.
class SeqpacketListener {
 public:
  explicit SeqpacketListener(const std::string& address);  // filesystem path or "@name"
  ~SeqpacketListener();
  SeqpacketListener(const SeqpacketListener&) = delete;
  SeqpacketListener& operator=(const SeqpacketListener&) = delete;
  // Waits up to `timeout` for a master; nullptr on timeout.
  std::unique_ptr<SeqpacketTransport> accept(std::chrono::milliseconds timeout);
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
  std::string address_;
};

}  // namespace grconv::can
