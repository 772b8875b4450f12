#pragma once
// A ROS master's liveness with a deadline. roscpp's own master calls (ros::master::check and every
// registration) wait for the answer without a time limit, and a master that is stopped but still holds its
// port (SIGSTOP, a hung host) accepts the connection and never answers: this asks getPid over XML-RPC on a
// non-blocking socket and gives up at the deadline. The address is resolved once, at construction, so a
// probe never waits on a name server either. No ROS type: usable from C++20 code and tests.
#include <netinet/in.h>

#include <string>

namespace grconv::ros1 {

class MasterProbe {
 public:
  // `uri`: http://HOST:PORT[/]. Throws grconv::Error when it does not parse or HOST does not resolve.
  MasterProbe(const std::string& uri, const std::string& caller_id);

  // True when the master answered getPid with success within `timeout_s`; otherwise false, with `why`
  // (connection refused, no answer within the deadline, a fault response) filled in.
  bool answers(double timeout_s, std::string& why) const;

  const std::string& uri() const { return uri_; }

 private:
  std::string uri_, request_;
  sockaddr_in address_{};
};

}  // namespace grconv::ros1
