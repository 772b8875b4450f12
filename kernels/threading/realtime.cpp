#include "kernels/threading/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "kernels/threading/thread_pool.hpp"

namespace grconv::kernels {

void make_thread_realtime(std::thread::native_handle_type thread, int priority) {
  if (priority < kMinRealtimePriority || priority > kMaxRealtimePriority)
    throw std::runtime_error("real-time priority " + std::to_string(priority) + " is outside " +
                             std::to_string(kMinRealtimePriority) + ".." + std::to_string(kMaxRealtimePriority));
  sched_param param{};
  param.sched_priority = priority;
  const int rc = pthread_setschedparam(thread, SCHED_FIFO, &param);
  if (rc == 0) return;
  std::string message = "SCHED_FIFO priority " + std::to_string(priority) + " refused: " + std::strerror(rc);
  if (rc == EPERM)
    message += " (run as root, give the program CAP_SYS_NICE, or raise RLIMIT_RTPRIO to " + std::to_string(priority) +
               ": LimitRTPRIO= in a systemd unit, rtprio in /etc/security/limits.conf)";
  throw std::runtime_error(message);
}

void make_pool_realtime(ThreadPool& pool, int priority) {
  for (int w = 1; w < pool.threads(); ++w) make_thread_realtime(pool.worker_handle(w), priority);
}

void lock_memory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE | MCL_ONFAULT) == 0) return;
  const int err = errno;
  std::string message = std::string("locking memory (mlockall) refused: ") + std::strerror(err);
  if (err == EPERM || err == ENOMEM)
    message +=
        " (run as root, give the program CAP_IPC_LOCK, or raise RLIMIT_MEMLOCK: LimitMEMLOCK=infinity in a "
        "systemd unit)";
  throw std::runtime_error(message);
}

ThreadScheduling thread_scheduling(std::thread::native_handle_type thread) {
  ThreadScheduling s;
  sched_param param{};
  if (pthread_getschedparam(thread, &s.policy, &param) != 0) throw std::runtime_error("pthread_getschedparam failed");
  s.priority = param.sched_priority;
  return s;
}

std::vector<ThreadScheduling> pool_scheduling(ThreadPool& pool) {
  std::vector<ThreadScheduling> out;
  for (int w = 1; w < pool.threads(); ++w) out.push_back(thread_scheduling(pool.worker_handle(w)));
  return out;
}

std::string describe(const ThreadScheduling& s) {
  switch (s.policy) {
    case SCHED_FIFO: return "SCHED_FIFO " + std::to_string(s.priority);
    case SCHED_RR: return "SCHED_RR " + std::to_string(s.priority);
    case SCHED_OTHER: return "SCHED_OTHER";
    case SCHED_BATCH: return "SCHED_BATCH";
    case SCHED_IDLE: return "SCHED_IDLE";
    default: return "policy " + std::to_string(s.policy);
  }
}

}  // namespace grconv::kernels
