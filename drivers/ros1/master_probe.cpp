#include "drivers/ros1/master_probe.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>

#include "model/base/error.hpp"

namespace grconv::ros1 {
namespace {

class Socket {
 public:
  Socket() : fd_(::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0)) {}
  ~Socket() {
    if (fd_ >= 0) ::close(fd_);
  }
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;
  int fd() const { return fd_; }

 private:
  int fd_;
};

using Clock = std::chrono::steady_clock;

// Waits for `events` on fd until the deadline; false at the deadline.
bool wait_for(int fd, short events, Clock::time_point deadline) {
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) return false;
    pollfd p{fd, events, 0};
    const int n = ::poll(&p, 1, static_cast<int>(left));
    if (n > 0) return true;
    if (n < 0 && errno != EINTR) return false;
  }
}

}  // namespace

MasterProbe::MasterProbe(const std::string& uri, const std::string& caller_id) : uri_(uri) {
  const std::string scheme = "http://";
  if (uri.compare(0, scheme.size(), scheme) != 0) throw Error("ROS master URI '" + uri + "' is not http://HOST:PORT");
  std::string rest = uri.substr(scheme.size());
  rest = rest.substr(0, rest.find('/'));
  const size_t colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == rest.size())
    throw Error("ROS master URI '" + uri + "' has no HOST:PORT");
  const std::string host = rest.substr(0, colon), port = rest.substr(colon + 1);
  addrinfo hints{};
  hints.ai_family = AF_INET;  // roscpp's own XML-RPC client speaks IPv4
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (::getaddrinfo(host.c_str(), port.c_str(), &hints, &found) != 0 || !found)
    throw Error("ROS master URI '" + uri + "': cannot resolve " + host);
  std::memcpy(&address_, found->ai_addr, sizeof address_);
  ::freeaddrinfo(found);
  const std::string body =
      "<?xml version=\"1.0\"?><methodCall><methodName>getPid</methodName><params><param><value><string>" + caller_id +
      "</string></value></param></params></methodCall>";
  request_ = "POST / HTTP/1.1\r\nHost: " + rest +
             "\r\nContent-Type: text/xml\r\nContent-Length: " + std::to_string(body.size()) +
             "\r\nConnection: close\r\n\r\n" + body;
}

bool MasterProbe::answers(double timeout_s, std::string& why) const {
  const auto deadline = Clock::now() +
                        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  Socket s;
  if (s.fd() < 0) {
    why = std::string("socket: ") + std::strerror(errno);
    return false;
  }
  if (::connect(s.fd(), reinterpret_cast<const sockaddr*>(&address_), sizeof address_) != 0 && errno != EINPROGRESS) {
    why = std::string("connect: ") + std::strerror(errno);
    return false;
  }
  if (!wait_for(s.fd(), POLLOUT, deadline)) {
    why = "no connection within the deadline";
    return false;
  }
  int err = 0;
  socklen_t len = sizeof err;
  ::getsockopt(s.fd(), SOL_SOCKET, SO_ERROR, &err, &len);
  if (err != 0) {
    why = std::string("connect: ") + std::strerror(err);
    return false;
  }
  for (size_t sent = 0; sent < request_.size();) {
    const ssize_t n = ::send(s.fd(), request_.data() + sent, request_.size() - sent, MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<size_t>(n);
    } else if (n < 0 && errno != EAGAIN && errno != EINTR) {
      why = std::string("send: ") + std::strerror(errno);
      return false;
    } else if (!wait_for(s.fd(), POLLOUT, deadline)) {
      why = "could not send within the deadline";
      return false;
    }
  }
  // The answer: HTTP 200 with a methodResponse whose first value, the status code, is 1.
  std::string reply;
  char buf[1024];
  while (reply.find("</methodResponse>") == std::string::npos) {
    if (!wait_for(s.fd(), POLLIN, deadline)) {
      why = "no answer within the deadline";
      return false;
    }
    const ssize_t n = ::recv(s.fd(), buf, sizeof buf, 0);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR) continue;
      why = std::string("recv: ") + std::strerror(errno);
      return false;
    }
    reply.append(buf, static_cast<size_t>(n));
    if (reply.size() > 65536) break;
  }
  if (reply.compare(0, 9, "HTTP/1.1 ") != 0 && reply.compare(0, 9, "HTTP/1.0 ") != 0) {
    why = "not an HTTP answer";
    return false;
  }
  if (reply.compare(9, 3, "200") != 0) {
    why = "HTTP status " + reply.substr(9, 3);
    return false;
  }
  const size_t value = reply.find("<value>");
  const size_t code = value == std::string::npos ? value : reply.find_first_of("0123456789-", value);
  if (reply.find("<fault>") != std::string::npos || code == std::string::npos || reply[code] != '1' ||
      std::isdigit(static_cast<unsigned char>(reply[code + 1]))) {
    why = "the master's getPid did not succeed";
    return false;
  }
  return true;
}

}  // namespace grconv::ros1
