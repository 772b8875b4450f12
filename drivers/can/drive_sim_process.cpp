#include "drivers/can/drive_sim_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "drivers/can/can_error.hpp"

extern char** environ;

namespace grconv::can {
namespace {

constexpr const char* kProgram = "grconv-can-drive-sim";

// A close-on-exec copy of `fd` numbered ≥ 10, so the child-side dup2 to 0/1/3 never collides with a source.
int high_cloexec_copy(int fd) {
  const int copy = ::fcntl(fd, F_DUPFD_CLOEXEC, 10);
  if (copy < 0) throw_errno(CanErrorKind::io, "fcntl(F_DUPFD_CLOEXEC)", errno);
  return copy;
}

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

}  // namespace

std::string find_drive_sim_program() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("GRCONV_CAN_DRIVE_SIM"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const fs::path& dir : {exe.parent_path(), exe.parent_path().parent_path()}) {
      if (fs::exists(dir / kProgram, ec)) return (dir / kProgram).string();
      if (fs::exists(dir / "firmware-host" / kProgram, ec)) return (dir / "firmware-host" / kProgram).string();
    }
  }
  return kProgram;
}

DriveSimProcess::DriveSimProcess(const Options& options) {
  const std::string program = options.program.empty() ? find_drive_sim_program() : options.program;
  const std::array<int, 2> pair = SeqpacketTransport::make_socketpair();
  bus_ = std::make_unique<SeqpacketTransport>(pair[0], "sim:" + program);
  int child_bus = pair[1];
  int to_child[2] = {-1, -1};
  int from_child[2] = {-1, -1};
  // Stream socketpairs rather than pipes, so writes can say MSG_NOSIGNAL: a dead child is an error, not SIGPIPE.
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, to_child) < 0 ||
      ::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, from_child) < 0) {
    const int err = errno;
    ::close(child_bus);
    for (int fd : {to_child[0], to_child[1], from_child[0], from_child[1]})
      if (fd >= 0) ::close(fd);
    throw_errno(CanErrorKind::io, "socketpair for the control channel", err);
  }
  int child_in = -1, child_out = -1, child_sock = -1;
  try {
    child_in = high_cloexec_copy(to_child[0]);
    child_out = high_cloexec_copy(from_child[1]);
    child_sock = high_cloexec_copy(child_bus);
  } catch (...) {
    for (int fd : {child_bus, to_child[0], to_child[1], from_child[0], from_child[1], child_in, child_out, child_sock})
      if (fd >= 0) ::close(fd);
    throw;
  }
  ::close(to_child[0]);
  ::close(from_child[1]);
  ::close(child_bus);
  control_fd_ = to_child[1];
  reply_fd_ = from_child[0];

  std::vector<std::string> args{program, "--fd", "3", "--control"};
  if (!options.config_path.empty()) {
    args.push_back("--config");
    args.push_back(options.config_path);
  }
  args.insert(args.end(), options.args.begin(), options.args.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, child_in, 0);
  posix_spawn_file_actions_adddup2(&actions, child_out, 1);
  posix_spawn_file_actions_adddup2(&actions, child_sock, 3);
  pid_t pid = -1;
  const int rc = ::posix_spawnp(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(child_in);
  ::close(child_out);
  ::close(child_sock);
  if (rc != 0) {
    close_fd(control_fd_);
    close_fd(reply_fd_);
    throw_errno(CanErrorKind::io, "cannot start the simulated drives '" + program + "'", rc);
  }
  pid_ = pid;
}

DriveSimProcess::~DriveSimProcess() {
  try {
    stop(std::chrono::milliseconds(1000));
  } catch (...) {
    // nothing sensible to do in a destructor
  }
  close_fd(control_fd_);
  close_fd(reply_fd_);
}

std::string DriveSimProcess::query(const std::string& line, std::chrono::milliseconds timeout) {
  if (pid_ <= 0 || control_fd_ < 0) throw CanError(CanErrorKind::io, "the simulated drives are not running");
  const std::string msg = line + "\n";
  std::size_t off = 0;
  while (off < msg.size()) {
    const ssize_t n = ::send(control_fd_, msg.data() + off, msg.size() - off, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_errno(CanErrorKind::peer_closed, "writing to the simulated drives", errno);
    }
    off += static_cast<std::size_t>(n);
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto nl = reply_buffer_.find('\n');
    if (nl != std::string::npos) {
      std::string reply = reply_buffer_.substr(0, nl);
      reply_buffer_.erase(0, nl + 1);
      return reply;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline -
                                                                            std::chrono::steady_clock::now());
    if (left.count() <= 0)
      throw CanError(CanErrorKind::timeout, "no answer from the simulated drives to '" + line + "'");
    pollfd p{reply_fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left.count()));
    if (r < 0 && errno != EINTR) throw_errno(CanErrorKind::io, "poll", errno);
    if (r <= 0) continue;
    char buf[4096];
    const ssize_t n = ::read(reply_fd_, buf, sizeof buf);
    if (n == 0) throw CanError(CanErrorKind::peer_closed, "the simulated drives exited while answering '" + line + "'");
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_errno(CanErrorKind::io, "reading from the simulated drives", errno);
    }
    reply_buffer_.append(buf, static_cast<std::size_t>(n));
  }
}

int DriveSimProcess::stop(std::chrono::milliseconds grace) {
  if (pid_ <= 0) return status_;
  if (control_fd_ >= 0) {
    static const char quit[] = "quit\n";
    (void)!::send(control_fd_, quit, sizeof quit - 1, MSG_NOSIGNAL);
    close_fd(control_fd_);  // EOF also means quit
  }
  const auto deadline = std::chrono::steady_clock::now() + grace;
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) break;
    if (r < 0 && errno != EINTR) {
      pid_ = -1;
      return status_;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      ::kill(pid_, SIGKILL);
      while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  pid_ = -1;
  status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return status_;
}

}  // namespace grconv::can
