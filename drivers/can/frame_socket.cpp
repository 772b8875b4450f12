#include "drivers/can/frame_socket.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <thread>
#include <utility>

#include "drivers/can/can_error.hpp"

namespace grconv::can {
namespace {

using Clock = std::chrono::steady_clock;

timespec to_timespec(std::chrono::nanoseconds d) {
  if (d.count() < 0) d = std::chrono::nanoseconds(0);
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(d.count() / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(d.count() % 1'000'000'000);
  return ts;
}

// Waits until `fd` has `events` or `deadline` passes; false on timeout. EINTR restarts with the remaining time.
bool wait_for(int fd, short events, Clock::time_point deadline, short& revents) {
  for (;;) {
    pollfd p{fd, events, 0};
    const timespec ts = to_timespec(deadline - Clock::now());
    const int n = ::ppoll(&p, 1, &ts, nullptr);
    if (n > 0) {
      revents = p.revents;
      return true;
    }
    if (n == 0) return false;
    if (errno != EINTR) throw_errno(CanErrorKind::io, "poll", errno);
  }
}

}  // namespace

FrameSocket::FrameSocket(int fd, std::string name) : fd_(fd), name_(std::move(name)) {
  if (fd_ < 0) throw CanError(CanErrorKind::bad_argument, "invalid fd for " + name_);
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags < 0 || ::fcntl(fd_, F_SETFL, flags | O_NONBLOCK) < 0) {
    const int err = errno;
    close();
    throw_errno(CanErrorKind::io, name_ + ": fcntl(O_NONBLOCK)", err);
  }
  const int on = 1;
  if (::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) < 0) {
    const int err = errno;
    close();
    throw_errno(CanErrorKind::io, name_ + ": setsockopt(SO_TIMESTAMPNS)", err);
  }
}

FrameSocket::~FrameSocket() { close(); }

FrameSocket::FrameSocket(FrameSocket&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), name_(std::move(other.name_)) {}

FrameSocket& FrameSocket::operator=(FrameSocket&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = std::exchange(other.fd_, -1);
    name_ = std::move(other.name_);
  }
  return *this;
}

void FrameSocket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void check_whole_write(long written, std::size_t expected, const std::string& where) {
  if (written < 0 || static_cast<std::size_t>(written) != expected)
    throw CanError(CanErrorKind::short_write, where + ": wrote " + std::to_string(written) + " of " +
                                                  std::to_string(expected) + " bytes of a frame");
}

void FrameSocket::write_message(const void* data, std::size_t size, std::chrono::milliseconds timeout) {
  if (fd_ < 0) throw CanError(CanErrorKind::io, name_ + ": send on a closed socket");
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const ssize_t n = ::send(fd_, data, size, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n >= 0) {
      check_whole_write(static_cast<long>(n), size, name_);
      return;
    }
    const int err = errno;
    if (err == EINTR) continue;
    if (err == EPIPE || err == ECONNRESET || err == ENOTCONN)
      throw_errno(CanErrorKind::peer_closed, name_ + ": send", err);
    if (err == ENETDOWN) throw_errno(CanErrorKind::io, name_ + ": send (interface down)", err);
    if (err != EAGAIN && err != EWOULDBLOCK && err != ENOBUFS) throw_errno(CanErrorKind::io, name_ + ": send", err);
    if (Clock::now() >= deadline)
      throw CanError(CanErrorKind::timeout, name_ + ": TX queue full for " + std::to_string(timeout.count()) + " ms");
    if (err == ENOBUFS) {
      // A full qdisc reports ENOBUFS while poll still says writable: back off briefly instead of spinning.
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    } else {
      short revents = 0;
      wait_for(fd_, POLLOUT, deadline, revents);
    }
  }
}

FrameSocket::ReadResult FrameSocket::read_message(void* data, std::size_t capacity, std::size_t& size,
                                                  std::chrono::nanoseconds timeout, RxInfo* info) {
  if (fd_ < 0) throw CanError(CanErrorKind::io, name_ + ": receive on a closed socket");
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    iovec iov{data, capacity};
    alignas(cmsghdr) unsigned char control[CMSG_SPACE(sizeof(timespec))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      if (err == ECONNRESET) throw_errno(CanErrorKind::peer_closed, name_ + ": receive", err);
      if (err == ENETDOWN) throw_errno(CanErrorKind::io, name_ + ": receive (interface down)", err);
      if (err != EAGAIN && err != EWOULDBLOCK) throw_errno(CanErrorKind::io, name_ + ": receive", err);
      short revents = 0;
      if (!wait_for(fd_, POLLIN, deadline, revents)) return ReadResult::timeout;
      continue;
    }
    if (n == 0) throw CanError(CanErrorKind::peer_closed, name_ + ": the other end closed the bus");
    if (msg.msg_flags & MSG_TRUNC)
      throw CanError(CanErrorKind::malformed_frame,
                     name_ + ": message longer than " + std::to_string(capacity) + " bytes (not a CAN frame)");
    size = static_cast<std::size_t>(n);
    if (info) {
      info->timestamp = std::chrono::nanoseconds(0);
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
          timespec ts{};
          std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
          info->timestamp = std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec);
        }
      }
    }
    return ReadResult::message;
  }
}

void FrameSocket::send_frame(const ::can_frame& frame, std::chrono::milliseconds timeout, TransportStats& stats) {
  validate_frame(frame);
  write_message(&frame, sizeof frame, timeout);
  ++stats.frames_sent;
}

void raise_if_fatal(const ::can_frame& error_frame, const std::string& where, TransportStats& stats) {
  ++stats.error_frames;
  const BusErrorReport r = decode_error_frame(error_frame);
  if (r.bus_off) throw CanError(CanErrorKind::bus_off, where + ": " + describe(r));
  if (r.error_passive) throw CanError(CanErrorKind::error_passive, where + ": " + describe(r));
}

}  // namespace grconv::can
