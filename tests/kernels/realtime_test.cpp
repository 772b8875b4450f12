// Real-time scheduling of the pool's workers: they really run on SCHED_FIFO at the priority asked for, a
// refusal says how to grant it, and locked memory stays locked.
#include <gtest/gtest.h>

#include <linux/capability.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/sanitizers.hpp"
#include "kernels/threading/realtime.hpp"
#include "kernels/threading/thread_pool.hpp"

namespace grconv::kernels {
namespace {

// Whether this process may use SCHED_FIFO (root, CAP_SYS_NICE or RLIMIT_RTPRIO): tried on a throwaway thread.
bool realtime_permitted() {
  bool ok = false;
  std::thread probe([&] {
    try {
      make_thread_realtime(pthread_self(), 1);
      ok = true;
    } catch (const std::runtime_error&) {
    }
  });
  probe.join();
  return ok;
}

// In a child process: no CAP_SYS_NICE / CAP_IPC_LOCK and real-time and lock limits of 0, as for an ordinary user.
void drop_realtime_permissions() {
  __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[2]{};
  if (syscall(SYS_capget, &header, data) != 0) std::_Exit(10);
  for (int cap : {CAP_SYS_NICE, CAP_IPC_LOCK}) {
    data[cap / 32].effective &= ~(1u << (cap % 32));
    data[cap / 32].permitted &= ~(1u << (cap % 32));
  }
  if (syscall(SYS_capset, &header, data) != 0) std::_Exit(11);
  const rlimit zero{0, 0};
  if (setrlimit(RLIMIT_RTPRIO, &zero) != 0 || setrlimit(RLIMIT_MEMLOCK, &zero) != 0) std::_Exit(12);
}

// Runs `body` in a forked child (it ends with std::_Exit) and returns its exit code, -1 when it did not exit.
// A plain fork, not a gtest death test: the threadsafe style re-executes the binary, which qemu-user (the
// aarch64 run) cannot do, and the fast style forks with this process's threads in an unknown state anyway.
template <class Body>
int exit_code_in_child(Body body) {
  const pid_t pid = fork();
  if (pid == 0) {
    body();
    std::_Exit(99);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

TEST(Realtime, PriorityOutsideTheRangeIsRefusedByName) {
  for (int priority : {0, -1, 100}) {
    try {
      make_thread_realtime(pthread_self(), priority);
      FAIL() << "priority " << priority << " accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("outside 1..99"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER) << "a refused request changes nothing";
}

TEST(Realtime, PoolWorkersRunOnSchedFifoAtThePriorityAsked) {
  if (!realtime_permitted()) GTEST_SKIP() << "this process may not use SCHED_FIFO (not root, no CAP_SYS_NICE)";
  ThreadPool pool(3);
  for (const ThreadScheduling& s : pool_scheduling(pool)) EXPECT_EQ(describe(s), "SCHED_OTHER");
  make_pool_realtime(pool, 7);
  const std::vector<ThreadScheduling> after = pool_scheduling(pool);
  ASSERT_EQ(after.size(), 2u);
  for (const ThreadScheduling& s : after) EXPECT_EQ(describe(s), "SCHED_FIFO 7");
  // What each worker sees from inside (the kernel's view, not our bookkeeping); tasks sleep briefly so that
  // every worker takes some. The calling thread (worker 0) is left as it was.
  std::vector<std::atomic<int>> seen(3);
  for (auto& s : seen) s = -1;
  std::atomic<int> sum{0};
  pool.parallel_for(60, [&](int task, int worker) {
    seen[size_t(worker)] = sched_getscheduler(0);
    sum += task;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  EXPECT_EQ(sum.load(), 60 * 59 / 2) << "the pool still runs every task once";
  EXPECT_EQ(seen[0].load(), SCHED_OTHER);
  for (int w = 1; w < 3; ++w)
    if (seen[size_t(w)] != -1) {
      EXPECT_EQ(seen[size_t(w)].load(), SCHED_FIFO) << "worker " << w;
    }
}

TEST(Realtime, RefusalSaysHowToGrantIt) {
  EXPECT_EQ(exit_code_in_child([] {
              drop_realtime_permissions();
              ThreadPool pool(2);
              try {
                make_pool_realtime(pool, 10);
              } catch (const std::runtime_error& e) {
                const std::string m = e.what();
                std::_Exit(
                    m.find("CAP_SYS_NICE") != std::string::npos && m.find("LimitRTPRIO") != std::string::npos ? 0 : 2);
              }
              std::_Exit(3);  // accepted without permission
            }),
            0);
  if (testing::kAddressSanitizer) return;  // ASan's mlockall succeeds without locking: no refusal to see
  EXPECT_EQ(exit_code_in_child([] {
              drop_realtime_permissions();
              try {
                lock_memory();
              } catch (const std::runtime_error& e) {
                std::_Exit(std::string(e.what()).find("LimitMEMLOCK") != std::string::npos ? 0 : 2);
              }
              std::_Exit(3);
            }),
            0);
}

// VmLck of /proc/self/status in kB (-1 when absent).
long locked_kb() {
  std::ifstream in("/proc/self/status");
  std::string key;
  long value = -1;
  while (in >> key) {
    if (key == "VmLck:") {
      in >> value;
      return value;
    }
    in.ignore(1 << 20, '\n');
  }
  return -1;
}

TEST(Realtime, LockedMemoryCountsEveryPageTouchedAfterwards) {
  rlimit limit{};
  getrlimit(RLIMIT_MEMLOCK, &limit);
  if (testing::kAddressSanitizer) GTEST_SKIP() << "ASan makes mlockall a no-op: nothing is locked to count";
  if (geteuid() != 0 && limit.rlim_cur != RLIM_INFINITY)
    GTEST_SKIP() << "not root and RLIMIT_MEMLOCK is " << limit.rlim_cur << " bytes: mlockall would be refused";
  EXPECT_EQ(exit_code_in_child([] {
              try {
                lock_memory();
              } catch (const std::runtime_error&) {
                std::_Exit(4);
              }
              const long before = locked_kb();
              std::vector<char> block(8 << 20);
              for (size_t i = 0; i < block.size(); i += 4096) block[i] = char(i);
              const long after = locked_kb();
              std::_Exit(before >= 0 && after - before >= 8 * 1024 - 64 ? 0 : 5);
            }),
            0);
}

}  // namespace
}  // namespace grconv::kernels
