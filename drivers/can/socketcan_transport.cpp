#include "drivers/can/socketcan_transport.hpp"

#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "drivers/can/can_error.hpp"

namespace grconv::can {
namespace {

int open_raw_socket() {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd >= 0) return fd;
  const int err = errno;
  if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT)
    throw_errno(CanErrorKind::unsupported,
                "socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: this kernel has no SocketCAN (load the can and can_raw "
                "modules, or use the seqpacket bus for simulation)",
                err);
  throw_errno(CanErrorKind::io, "socket(PF_CAN, SOCK_RAW, CAN_RAW)", err);
}

void set_option(int fd, int option, const void* value, socklen_t size, const std::string& what) {
  if (::setsockopt(fd, SOL_CAN_RAW, option, value, size) == 0) return;
  const int err = errno;
  if (err == ENOPROTOOPT) throw_errno(CanErrorKind::unsupported, what + " (kernel lacks the option)", err);
  throw_errno(CanErrorKind::io, what, err);
}

}  // namespace

bool socketcan_supported() {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

SocketCanTransport::SocketCanTransport(const std::string& interface, const SocketCanOptions& options)
    : options_(options) {
  if (interface.empty() || interface.size() >= IFNAMSIZ)
    throw CanError(CanErrorKind::bad_argument,
                   "CAN interface name '" + interface + "' must be 1.." + std::to_string(IFNAMSIZ - 1) + " characters");
  if (interface.find('/') != std::string::npos || interface.find(' ') != std::string::npos)
    throw CanError(CanErrorKind::bad_argument, "CAN interface name '" + interface + "' has '/' or a space");
  const int fd = open_raw_socket();
  socket_ = FrameSocket(fd, "socketcan:" + interface);  // owns fd from here on

  if (interface != "any") {
    ifreq ifr{};
    std::memcpy(ifr.ifr_name, interface.c_str(), interface.size());
    if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
      const int err = errno;
      if (err == ENODEV)
        throw CanError(CanErrorKind::no_such_interface,
                       "'" + interface + "' does not exist (create a virtual one: see docs/can.md)");
      throw_errno(CanErrorKind::io, "SIOCGIFINDEX " + interface, err);
    }
    ifindex_ = ifr.ifr_ifindex;
    if (options_.fd_frames) {
      if (::ioctl(fd, SIOCGIFMTU, &ifr) < 0) throw_errno(CanErrorKind::io, "SIOCGIFMTU " + interface, errno);
      if (ifr.ifr_mtu != static_cast<int>(CANFD_MTU))
        throw CanError(CanErrorKind::bad_argument,
                       interface + " is not CAN FD capable (MTU " + std::to_string(ifr.ifr_mtu) + ")");
    }
  }

  const int loopback = options_.loopback ? 1 : 0;
  set_option(fd, CAN_RAW_LOOPBACK, &loopback, sizeof loopback, "CAN_RAW_LOOPBACK");
  const int own = options_.receive_own ? 1 : 0;
  set_option(fd, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own, "CAN_RAW_RECV_OWN_MSGS");
  set_option(fd, CAN_RAW_ERR_FILTER, &options_.error_mask, sizeof options_.error_mask, "CAN_RAW_ERR_FILTER");
  if (options_.fd_frames) {
    const int on = 1;
    set_option(fd, CAN_RAW_FD_FRAMES, &on, sizeof on, "CAN_RAW_FD_FRAMES");
  }
  if (options_.filters) set_filters(*options_.filters);

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex_;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
    const int err = errno;
    if (err == ENODEV) throw CanError(CanErrorKind::no_such_interface, interface + " is not a CAN interface");
    if (err == ENETDOWN)
      throw_errno(CanErrorKind::io, "bind " + interface + " (interface is down: ip link set up)", err);
    throw_errno(CanErrorKind::io, "bind " + interface, err);
  }
}

void SocketCanTransport::set_filters(std::span<const ::can_filter> filters) {
  for (const ::can_filter& f : filters) {
    if (f.can_id & CAN_ERR_FLAG)
      throw CanError(CanErrorKind::bad_argument,
                     "receive filter with CAN_ERR_FLAG: use the error mask for error frames");
  }
  set_option(socket_.fd(), CAN_RAW_FILTER, filters.empty() ? nullptr : filters.data(),
             static_cast<socklen_t>(filters.size() * sizeof(::can_filter)), "CAN_RAW_FILTER");
}

void SocketCanTransport::send(const ::can_frame& frame, std::chrono::milliseconds timeout) {
  socket_.send_frame(frame, timeout, stats_);
}

void SocketCanTransport::send_fd(const ::canfd_frame& frame, std::chrono::milliseconds timeout) {
  if (!options_.fd_frames) throw CanError(CanErrorKind::bad_argument, name() + ": CAN FD not enabled (fd_frames)");
  if (frame.len > CANFD_MAX_DLEN)
    throw CanError(CanErrorKind::bad_argument, "CAN FD payload of " + std::to_string(frame.len) + " bytes (max 64)");
  socket_.write_message(&frame, CANFD_MTU, timeout);
  ++stats_.frames_sent;
}

bool SocketCanTransport::receive_any(::canfd_frame& frame, bool& is_fd, std::chrono::nanoseconds timeout,
                                     RxInfo* info) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    std::size_t size = 0;
    const auto left = deadline - std::chrono::steady_clock::now();
    if (socket_.read_message(&frame, sizeof frame, size, left, info) == FrameSocket::ReadResult::timeout) return false;
    if (size == CAN_MTU) {
      is_fd = false;
    } else if (size == CANFD_MTU && options_.fd_frames) {
      is_fd = true;
    } else {
      throw CanError(CanErrorKind::malformed_frame,
                     name() + ": received " + std::to_string(size) + " bytes (a CAN frame is 16, CAN FD 72)");
    }
    if (frame.can_id & CAN_ERR_FLAG) {
      ::can_frame classic{};
      std::memcpy(&classic, &frame, sizeof classic);
      raise_if_fatal(classic, name(), stats_);
      continue;
    }
    ++stats_.frames_received;
    return true;
  }
}

bool SocketCanTransport::receive(::can_frame& frame, std::chrono::nanoseconds timeout, RxInfo* info) {
  ::canfd_frame any{};
  bool is_fd = false;
  if (!receive_any(any, is_fd, timeout, info)) return false;
  if (is_fd && any.len > CAN_MAX_DLEN)
    throw CanError(CanErrorKind::malformed_frame, name() + ": CAN FD frame with " + std::to_string(any.len) +
                                                      " bytes where a classic frame was expected (use receive_fd)");
  std::memcpy(&frame, &any, sizeof frame);
  if (is_fd) {
    frame.__pad = 0;  // canfd_frame.flags sits here; a classic frame has none
    frame.__res0 = 0;
    frame.len8_dlc = 0;
  }
  validate_frame(frame);
  return true;
}

bool SocketCanTransport::receive_fd(::canfd_frame& frame, std::chrono::nanoseconds timeout, RxInfo* info) {
  if (!options_.fd_frames) throw CanError(CanErrorKind::bad_argument, name() + ": CAN FD not enabled (fd_frames)");
  bool is_fd = false;
  if (!receive_any(frame, is_fd, timeout, info)) return false;
  if (!is_fd) std::memset(reinterpret_cast<unsigned char*>(&frame) + CAN_MTU, 0, CANFD_MTU - CAN_MTU);
  return true;
}

}  // namespace grconv::can
