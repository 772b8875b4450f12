#pragma once
// A mutex with priority inheritance (PTHREAD_PRIO_INHERIT): when the real-time cycle thread waits for a lock
// held by an ordinary thread (the controller calling snapshot()), the holder runs at the waiter's priority
// until it unlocks, so a loaded machine cannot stall the SYNC cycle behind it. BasicLockable: use it with
// std::lock_guard / std::unique_lock and std::condition_variable_any.
#include <pthread.h>

#include <cerrno>
#include <system_error>

namespace grconv::can {

class PiMutex {
 public:
  PiMutex() {
    pthread_mutexattr_t attr;
    pthread_mutexattr_init(&attr);
    pthread_mutexattr_setprotocol(&attr, PTHREAD_PRIO_INHERIT);
    const int rc = pthread_mutex_init(&m_, &attr);
    pthread_mutexattr_destroy(&attr);
    if (rc != 0) throw std::system_error(rc, std::generic_category(), "pthread_mutex_init(PTHREAD_PRIO_INHERIT)");
  }
  ~PiMutex() { pthread_mutex_destroy(&m_); }
  PiMutex(const PiMutex&) = delete;
  PiMutex& operator=(const PiMutex&) = delete;

  void lock() {
    const int rc = pthread_mutex_lock(&m_);
    if (rc != 0) throw std::system_error(rc, std::generic_category(), "pthread_mutex_lock");
  }
  bool try_lock() { return pthread_mutex_trylock(&m_) == 0; }
  void unlock() { pthread_mutex_unlock(&m_); }

 private:
  pthread_mutex_t m_;
};

}  // namespace grconv::can
