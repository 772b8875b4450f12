#pragma once
// A fixed set of worker threads, created once (per network), reused for every layer of every frame.
// parallel_for hands out task indices from an atomic counter; the calling thread works as worker 0, so
// ThreadPool(1) runs everything inline with no thread at all. A dispatch allocates nothing and creates no
// thread: workers spin briefly after each job (layers follow each other within microseconds), then sleep
// on a futex (std::atomic::wait) so an idle pool costs no CPU.
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "kernels/threading/function_ref.hpp"

namespace grconv::kernels {

class ThreadPool {
 public:
  // threads ≥ 1 (throws std::invalid_argument otherwise); threads − 1 workers are started here.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  // The OS thread of worker w ∈ [1, threads()) (worker 0 is whichever thread calls parallel_for), for
  // scheduling settings (kernels/threading/realtime.hpp).
  std::thread::native_handle_type worker_handle(int worker);

  // Runs fn(task, worker) once for every task in [0, tasks) and returns when all have finished.
  // worker ∈ [0, threads()) names the thread running the task (index per-thread scratch with it).
  // fn must not throw. Not reentrant: one parallel_for at a time per pool (kernels never nest them).
  void parallel_for(int tasks, FunctionRef<void(int task, int worker)> fn);

 private:
  void worker_loop(int worker);
  void run_tasks(int worker);

  std::vector<std::thread> workers_;
  // The current job; written by the caller before generation_ is bumped (release), read by workers after
  // they observe the new generation (acquire).
  FunctionRef<void(int, int)>* job_ = nullptr;
  int job_tasks_ = 0;
  std::atomic<int> next_task_{0};
  std::atomic<int> unfinished_workers_{0};
  std::atomic<uint32_t> generation_{0};
  std::atomic<bool> stop_{false};
};

}  // namespace grconv::kernels
