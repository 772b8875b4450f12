#pragma once
// Real-time scheduling for the threads that run the network. Under the default policy (CFS) any other task can
// take a core from one worker for a scheduler slice, and every other worker then waits for it at the next
// layer's barrier: that was every p99 frame on the 2-core build machine (docs/performance.md, "Jitter").
// SCHED_FIFO threads are preempted only by higher real-time priorities and the kernel's own work. Linux keeps
// 5 % of each second for ordinary tasks (sched_rt_runtime_us), so a real-time thread that never sleeps is
// throttled; a camera-paced node sleeps between frames and never is.
#include <string>
#include <thread>
#include <vector>

namespace grconv::kernels {

class ThreadPool;

struct ThreadScheduling {
  int policy = 0;    // SCHED_OTHER, SCHED_FIFO, ...
  int priority = 0;  // the static priority (0 for SCHED_OTHER)
};

constexpr int kMinRealtimePriority = 1, kMaxRealtimePriority = 99;  // SCHED_FIFO's range on Linux

// Puts `thread` on SCHED_FIFO at `priority` (kMinRealtimePriority..kMaxRealtimePriority). Throws
// std::runtime_error with the reason and the fix when the system refuses it (EPERM: run as root, give the
// program CAP_SYS_NICE, or raise RLIMIT_RTPRIO to `priority`, e.g. LimitRTPRIO= in its systemd unit).
void make_thread_realtime(std::thread::native_handle_type thread, int priority);

// The same for every worker thread of `pool` (not the thread that calls parallel_for: see ThreadPool).
void make_pool_realtime(ThreadPool& pool, int priority);

// Locks the process's pages in memory, now and as they are first touched (mlockall with MCL_ONFAULT, so
// thread stacks are not populated in full), so that no frame waits on reclaim or swap. Throws
// std::runtime_error (EPERM / ENOMEM: RLIMIT_MEMLOCK, CAP_IPC_LOCK, LimitMEMLOCK= in a unit).
void lock_memory();

ThreadScheduling thread_scheduling(std::thread::native_handle_type thread);
// Each worker of `pool`, in order 1 .. threads() − 1.
std::vector<ThreadScheduling> pool_scheduling(ThreadPool& pool);
std::string describe(const ThreadScheduling& s);  // "SCHED_FIFO 50", "SCHED_OTHER"

}  // namespace grconv::kernels
