#include "kernels/threading/thread_pool.hpp"

#include <stdexcept>
#include <string>

namespace grconv::kernels {
namespace {

// About 20–50 µs of spinning before a worker (or the waiting caller) sleeps: long enough to bridge the gap
// between two layers of one frame, short enough not to steal a shared core from other work when idle.
constexpr int kSpinIterations = 2500;  // pause is ~18 ns on Zen 5

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  __asm__ volatile("yield");
#else
  std::this_thread::yield();
#endif
}

// Waits until `value` differs from `old`: spin first, then sleep on the futex.
template <class T>
T wait_for_change(const std::atomic<T>& value, T old) {
  for (int i = 0; i < kSpinIterations; ++i) {
    const T now = value.load(std::memory_order_acquire);
    if (now != old) return now;
    cpu_relax();
  }
  T now;
  while ((now = value.load(std::memory_order_acquire)) == old) value.wait(old, std::memory_order_acquire);
  return now;
}

}  // namespace

ThreadPool::ThreadPool(int threads) {
  if (threads < 1) throw std::invalid_argument("thread pool: threads = " + std::to_string(threads) + " (must be ≥ 1)");
  workers_.reserve(static_cast<size_t>(threads - 1));
  for (int w = 1; w < threads; ++w) workers_.emplace_back([this, w] { worker_loop(w); });
}

ThreadPool::~ThreadPool() {
  stop_.store(true, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (auto& t : workers_) t.join();
}

std::thread::native_handle_type ThreadPool::worker_handle(int worker) {
  if (worker < 1 || worker >= threads())
    throw std::out_of_range("thread pool: worker " + std::to_string(worker) + " of " + std::to_string(threads()));
  return workers_[static_cast<size_t>(worker - 1)].native_handle();
}

void ThreadPool::run_tasks(int worker) {
  const int tasks = job_tasks_;
  for (;;) {
    const int task = next_task_.fetch_add(1, std::memory_order_relaxed);
    if (task >= tasks) return;
    (*job_)(task, worker);
  }
}

void ThreadPool::worker_loop(int worker) {
  uint32_t seen = 0;
  for (;;) {
    seen = wait_for_change(generation_, seen);
    if (stop_.load(std::memory_order_relaxed)) return;
    run_tasks(worker);
    if (unfinished_workers_.fetch_sub(1, std::memory_order_acq_rel) == 1) unfinished_workers_.notify_one();
  }
}

void ThreadPool::parallel_for(int tasks, FunctionRef<void(int, int)> fn) {
  if (tasks <= 0) return;
  if (workers_.empty() || tasks == 1) {
    for (int t = 0; t < tasks; ++t) fn(t, 0);
    return;
  }
  job_ = &fn;
  job_tasks_ = tasks;
  next_task_.store(0, std::memory_order_relaxed);
  unfinished_workers_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);  // publishes the job to the workers
  generation_.notify_all();
  run_tasks(0);
  // Every worker checks in for every job, so none can still be reading job_ when the next one is set.
  int left = unfinished_workers_.load(std::memory_order_acquire);
  while (left != 0) left = wait_for_change(unfinished_workers_, left);
  job_ = nullptr;
}

}  // namespace grconv::kernels
