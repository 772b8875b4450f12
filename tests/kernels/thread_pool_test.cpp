// The persistent thread pool: every task runs exactly once, on a valid worker, workers persist across jobs,
// and the work really spreads over threads.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "kernels/threading/thread_pool.hpp"

namespace grconv::kernels {
namespace {

TEST(ThreadPool, RejectsZeroThreads) {
  EXPECT_THROW(ThreadPool(0), std::invalid_argument);
  EXPECT_THROW(ThreadPool(-3), std::invalid_argument);
}

TEST(ThreadPool, EveryTaskRunsExactlyOnce) {
  for (int threads : {1, 2, 3, 8}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (int tasks : {0, 1, 2, 3, 7, 64, 1000}) {
      std::vector<std::atomic<int>> hits(static_cast<size_t>(tasks));
      std::atomic<int> bad_worker{0};
      pool.parallel_for(tasks, [&](int task, int worker) {
        hits[static_cast<size_t>(task)].fetch_add(1);
        if (worker < 0 || worker >= threads) bad_worker.fetch_add(1);
      });
      for (int t = 0; t < tasks; ++t)
        ASSERT_EQ(hits[static_cast<size_t>(t)].load(), 1) << "task " << t << " threads " << threads;
      EXPECT_EQ(bad_worker.load(), 0);
    }
  }
}

TEST(ThreadPool, ManyConsecutiveJobsReuseTheSameWorkers) {
  ThreadPool pool(2);
  std::mutex m;
  std::set<std::thread::id> ids;
  long long sum = 0;
  for (int job = 0; job < 5000; ++job) {
    std::atomic<long long> job_sum{0};
    pool.parallel_for(4, [&](int task, int) {
      job_sum.fetch_add(task + job);
      std::lock_guard lock(m);
      ids.insert(std::this_thread::get_id());
    });
    sum += job_sum.load();
  }
  // Σ over jobs of (0+1+2+3 + 4·job)
  EXPECT_EQ(sum, 5000LL * 6 + 4LL * (4999LL * 5000 / 2));
  EXPECT_LE(ids.size(), 2u) << "parallel_for must not create threads";
}

TEST(ThreadPool, WorkerIndexIsStableForAThread) {
  ThreadPool pool(3);
  std::mutex m;
  std::vector<std::set<std::thread::id>> by_worker(3);
  for (int job = 0; job < 200; ++job)
    pool.parallel_for(9, [&](int, int worker) {
      std::lock_guard lock(m);
      by_worker[static_cast<size_t>(worker)].insert(std::this_thread::get_id());
    });
  for (const auto& s : by_worker) EXPECT_LE(s.size(), 1u);
  ASSERT_EQ(by_worker[0].size(), 1u);
  EXPECT_EQ(*by_worker[0].begin(), std::this_thread::get_id()) << "the caller is worker 0";
}

// Two sleeping tasks take about one sleep on two threads: they overlap. (Sleeping, not computing, so the
// test holds on a loaded machine.)
TEST(ThreadPool, TasksRunConcurrently) {
  ThreadPool pool(2);
  std::atomic<int> arrived{0};
  std::atomic<bool> both_seen{true};
  pool.parallel_for(2, [&](int, int) {
    arrived.fetch_add(1);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (arrived.load() < 2) {
      if (std::chrono::steady_clock::now() > until) {
        both_seen = false;
        return;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
  });
  EXPECT_TRUE(both_seen.load()) << "the second task never ran while the first was running";
}

TEST(ThreadPool, IdleWorkersWakeUpAfterSleeping) {
  ThreadPool pool(2);
  std::atomic<int> count{0};
  pool.parallel_for(2, [&](int, int) { count.fetch_add(1); });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // past the spin window: workers sleep on the futex
  std::set<int> workers;
  std::mutex m;
  for (int i = 0; i < 20 && workers.size() < 2; ++i)
    pool.parallel_for(2, [&](int, int worker) {
      count.fetch_add(1);
      std::lock_guard lock(m);
      workers.insert(worker);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    });
  EXPECT_EQ(workers.size(), 2u);
}

}  // namespace
}  // namespace grconv::kernels
