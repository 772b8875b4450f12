#pragma once
// Runs grconv-can-drive-sim as a child process on the far end of a socketpair(AF_UNIX, SOCK_SEQPACKET): the
// master gets a real bus to real simulated drives in another process. The child's stdin/stdout carry control
// lines and one JSON reply per line (fault injection, statistics); it exits when told, when its stdin closes
// or when the bus closes, so it never outlives its parent for long.
#include <sys/types.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "drivers/can/seqpacket_transport.hpp"

namespace grconv::can {

// $GRCONV_CAN_DRIVE_SIM, else grconv-can-drive-sim next to this executable (or one folder up, as in the build
// tree's firmware-host/), else the plain name (PATH).
std::string find_drive_sim_program();

class DriveSimProcess {
 public:
  struct Options {
    std::string program;            // empty: find_drive_sim_program()
    std::string config_path;        // bus configuration the drives are built from
    std::vector<std::string> args;  // more arguments (e.g. "--nodes", "1,2")
  };
  explicit DriveSimProcess(const Options& options);  // throws CanError(io) if it cannot start
  ~DriveSimProcess();
  DriveSimProcess(const DriveSimProcess&) = delete;
  DriveSimProcess& operator=(const DriveSimProcess&) = delete;

  SeqpacketTransport& bus() { return *bus_; }  // the master's end

  // Sends one control line and returns the simulator's one-line JSON answer (throws CanError(timeout)).
  std::string query(const std::string& line, std::chrono::milliseconds timeout = std::chrono::milliseconds(2000));

  // Asks the simulator to quit, waits up to `grace`, then kills it. Returns its exit status (128+signal if
  // killed). Idempotent.
  int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(2000));
  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int control_fd_ = -1;  // child's stdin
  int reply_fd_ = -1;    // child's stdout
  std::string reply_buffer_;
  std::unique_ptr<SeqpacketTransport> bus_;
  int status_ = -1;
};

}  // namespace grconv::can
