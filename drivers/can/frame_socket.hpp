#pragma once
// One owned, non-blocking, message-oriented socket carrying one CAN frame per message: the I/O both transports
// share (poll with a deadline, recvmsg with SO_TIMESTAMPNS, whole-frame writes, error-frame decoding).
#include <chrono>
#include <string>

#include "drivers/can/transport.hpp"

namespace grconv::can {

class FrameSocket {
 public:
  FrameSocket() = default;
  FrameSocket(int fd, std::string name);  // takes ownership; sets O_NONBLOCK and SO_TIMESTAMPNS
  ~FrameSocket();
  FrameSocket(FrameSocket&& other) noexcept;
  FrameSocket& operator=(FrameSocket&& other) noexcept;
  FrameSocket(const FrameSocket&) = delete;
  FrameSocket& operator=(const FrameSocket&) = delete;

  int fd() const { return fd_; }
  const std::string& name() const { return name_; }
  bool is_open() const { return fd_ >= 0; }

  // Writes `size` bytes as one message; waits for POLLOUT on EAGAIN/ENOBUFS up to `timeout`.
  void write_message(const void* data, std::size_t size, std::chrono::milliseconds timeout);

  enum class ReadResult { message, timeout };
  // Reads one message of at most `capacity` bytes (a longer one throws malformed_frame, not truncated silently);
  // `size` gets its length. A closed peer throws peer_closed.
  ReadResult read_message(void* data, std::size_t capacity, std::size_t& size, std::chrono::nanoseconds timeout,
                          RxInfo* info);

  // Frame-level helpers on top: exact 16-byte frames; error frames → typed errors (see CanTransport::receive).
  void send_frame(const ::can_frame& frame, std::chrono::milliseconds timeout, TransportStats& stats);
  void close();

 private:
  int fd_ = -1;
  std::string name_;
};

// What a transport does with a received error frame: bus-off and error-passive throw, others are counted.
void raise_if_fatal(const ::can_frame& error_frame, const std::string& where, TransportStats& stats);

// Throws short_write unless `written` == `expected` (kept apart so the rule is tested on its own).
void check_whole_write(long written, std::size_t expected, const std::string& where);

}  // namespace grconv::can
