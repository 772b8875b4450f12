#include "drivers/can/seqpacket_transport.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstring>

#include "drivers/can/can_error.hpp"

namespace grconv::can {
namespace {

// Fills a sockaddr_un for a path or "@abstract" name; returns the address length to pass to bind/connect.
socklen_t make_address(const std::string& address, sockaddr_un& addr) {
  addr = sockaddr_un{};
  addr.sun_family = AF_UNIX;
  if (address.empty() || address.size() >= sizeof addr.sun_path)
    throw CanError(CanErrorKind::bad_argument, "unix bus address '" + address + "' must be 1.." +
                                                   std::to_string(sizeof addr.sun_path - 1) + " characters");
  std::memcpy(addr.sun_path, address.data(), address.size());
  if (address[0] == '@') addr.sun_path[0] = '\0';  // abstract namespace: no file, gone with the process
  return static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + address.size() + (address[0] == '@' ? 0 : 1));
}

}  // namespace

SeqpacketTransport::SeqpacketTransport(int fd, std::string name)
    : socket_(fd, std::move(name)), filters_{::can_filter{0, 0}} {
  int type = 0;
  socklen_t len = sizeof type;
  if (::getsockopt(socket_.fd(), SOL_SOCKET, SO_TYPE, &type, &len) < 0 || type != SOCK_SEQPACKET)
    throw CanError(CanErrorKind::bad_argument,
                   socket_.name() + ": fd " + std::to_string(socket_.fd()) + " is not a SOCK_SEQPACKET socket");
}

std::array<int, 2> SeqpacketTransport::make_socketpair() {
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv) < 0)
    throw_errno(CanErrorKind::io, "socketpair(AF_UNIX, SOCK_SEQPACKET)", errno);
  return {sv[0], sv[1]};
}

std::unique_ptr<SeqpacketTransport> SeqpacketTransport::connect(const std::string& address) {
  sockaddr_un addr;
  const socklen_t len = make_address(address, addr);
  const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  if (fd < 0) throw_errno(CanErrorKind::io, "socket(AF_UNIX, SOCK_SEQPACKET)", errno);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), len) < 0) {
    const int err = errno;
    ::close(fd);
    if (err == ENOENT || err == ECONNREFUSED)
      throw_errno(CanErrorKind::no_such_interface, "no simulated CAN bus listening at '" + address + "'", err);
    throw_errno(CanErrorKind::io, "connect " + address, err);
  }
  return std::make_unique<SeqpacketTransport>(fd, "unix:" + address);
}

void SeqpacketTransport::send(const ::can_frame& frame, std::chrono::milliseconds timeout) {
  if (is_error_frame(frame))
    throw CanError(CanErrorKind::bad_argument,
                   "error frames are reported by controllers, not sent: " + describe(frame));
  socket_.send_frame(frame, timeout, stats_);
}

void SeqpacketTransport::send_error_frame(const ::can_frame& error_frame) {
  decode_error_frame(error_frame);  // validates
  socket_.write_message(&error_frame, sizeof error_frame, std::chrono::milliseconds(20));
}

void SeqpacketTransport::send_raw(const void* data, std::size_t size) {
  socket_.write_message(data, size, std::chrono::milliseconds(20));
}

void SeqpacketTransport::set_filters(std::span<const ::can_filter> filters) {
  for (const ::can_filter& f : filters) {
    if (f.can_id & CAN_ERR_FLAG)
      throw CanError(CanErrorKind::bad_argument,
                     "receive filter with CAN_ERR_FLAG: use the error mask for error frames");
  }
  filters_.assign(filters.begin(), filters.end());
}

bool SeqpacketTransport::receive(::can_frame& frame, std::chrono::nanoseconds timeout, RxInfo* info) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  // Larger than a frame so a wrong-sized message is measured and named, not silently cut.
  alignas(::can_frame) unsigned char buf[CANFD_MTU];
  for (;;) {
    std::size_t size = 0;
    const auto left = deadline - std::chrono::steady_clock::now();
    if (socket_.read_message(buf, sizeof buf, size, left, info) == FrameSocket::ReadResult::timeout) return false;
    if (size != kFrameBytes)
      throw CanError(CanErrorKind::malformed_frame,
                     name() + ": message of " + std::to_string(size) + " bytes (a can_frame is 16)");
    std::memcpy(&frame, buf, sizeof frame);
    if (is_error_frame(frame)) {
      raise_if_fatal(frame, name(), stats_);
      continue;
    }
    validate_frame(frame);
    if (!passes_filters(filters_, frame)) {
      ++stats_.frames_filtered;
      continue;
    }
    ++stats_.frames_received;
    return true;
  }
}

SeqpacketListener::SeqpacketListener(const std::string& address) : address_(address) {
  sockaddr_un addr;
  const socklen_t len = make_address(address, addr);
  fd_ = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw_errno(CanErrorKind::io, "socket(AF_UNIX, SOCK_SEQPACKET)", errno);
  if (address[0] != '@') ::unlink(address.c_str());  // a stale socket file from a previous run
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), len) < 0 || ::listen(fd_, 1) < 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw_errno(CanErrorKind::io, "listen on " + address, err);
  }
}

SeqpacketListener::~SeqpacketListener() {
  if (fd_ >= 0) ::close(fd_);
  if (!address_.empty() && address_[0] != '@') ::unlink(address_.c_str());
}

std::unique_ptr<SeqpacketTransport> SeqpacketListener::accept(std::chrono::milliseconds timeout) {
  pollfd p{fd_, POLLIN, 0};
  int n = 0;
  do {
    n = ::poll(&p, 1, static_cast<int>(timeout.count()));
  } while (n < 0 && errno == EINTR);
  if (n < 0) throw_errno(CanErrorKind::io, "poll " + address_, errno);
  if (n == 0) return nullptr;
  const int fd = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
  if (fd < 0) throw_errno(CanErrorKind::io, "accept " + address_, errno);
  return std::make_unique<SeqpacketTransport>(fd, "unix:" + address_);
}

}  // namespace grconv::can
