#include "core/thread_pool.h"

#include <sched.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <new>
#include <thread>
#include <vector>

namespace facet {
namespace {

using Clock = std::chrono::steady_clock;

inline void cpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}

// Waits until done() holds: a few microseconds of spinning, then sched_yield() (on a core
// that another program wants, it runs that program) until `patience` is over. Returns false
// if it gave up.
template <class Done>
bool politeWait(Done&& done, Clock::duration patience) {
  for (int i = 0; i < 1000; ++i) {
    if (done()) return true;
    cpuRelax();
  }
  const Clock::time_point until = Clock::now() + patience;
  while (Clock::now() < until) {
    if (done()) return true;
    sched_yield();
  }
  return done();
}

class Pool {
 public:
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
  }

  void run(int n, void (*job)(void*, int), void* ctx) {
    if (pid_ != getpid()) {  // a forked child has none of its parent's threads
      new std::vector<std::thread>(std::move(workers_));  // not joinable here: left alone
      workers_.clear();
      // The parent's workers may have held the lock when it forked: a fresh one.
      new (&mutex_) std::mutex();
      new (&wake_) std::condition_variable();
      sleepers_ = 0;
      pid_ = getpid();
    }
    // A new worker starts from the last loop published, so that it waits for the next one
    // (it must not take that one, whose job is gone, for new).
    const uint64_t last = loop_.load(std::memory_order_relaxed) >> 8;
    while (static_cast<int>(workers_.size()) < n - 1) {
      const int k = static_cast<int>(workers_.size()) + 1;
      workers_.emplace_back([this, k, last] { work(k, last); });
    }
    job_ = job;
    ctx_ = ctx;
    pending_.store(n - 1, std::memory_order_relaxed);
    {
      // Under the lock: a worker going to sleep either sees the new loop or is counted.
      std::lock_guard<std::mutex> lock(mutex_);
      const uint64_t gen = (loop_.load(std::memory_order_relaxed) >> 8) + 1;
      loop_.store(gen << 8 | static_cast<uint64_t>(n), std::memory_order_release);
      if (sleepers_ > 0) wake_.notify_all();
    }
    job(ctx, 0);
    // The others finish about when this one does (the loops balance their blocks): wait
    // without sleeping.
    while (!politeWait([&] { return pending_.load(std::memory_order_acquire) == 0; },
                       std::chrono::hours(1))) {
    }
  }

 private:
  void work(int k, uint64_t seen) {  // seen: the generation of the last loop seen
    for (;;) {
      uint64_t word = 0;
      auto fresh = [&] {
        word = loop_.load(std::memory_order_acquire);
        return (word >> 8) != seen;
      };
      // Between the step's loops: a few milliseconds at most; longer, sleep.
      if (!politeWait(fresh, std::chrono::milliseconds(5))) {
        std::unique_lock<std::mutex> lock(mutex_);
        ++sleepers_;
        wake_.wait(lock, [&] { return stop_ || fresh(); });
        --sleepers_;
        if (stop_) return;
      }
      seen = word >> 8;
      if (k < static_cast<int>(word & 0xFF)) {
        job_(ctx_, k);
        pending_.fetch_sub(1, std::memory_order_acq_rel);
      }
    }
  }

  // A loop's generation (high bits) and thread count (low 8 bits), published together so a
  // worker never pairs one loop's count with another's generation.
  alignas(64) std::atomic<uint64_t> loop_{0};
  alignas(64) std::atomic<int> pending_{0};
  alignas(64) void (*job_)(void*, int) = nullptr;
  void* ctx_ = nullptr;
  std::mutex mutex_;
  std::condition_variable wake_;
  int sleepers_ = 0;
  bool stop_ = false;
  std::vector<std::thread> workers_;
  pid_t pid_ = getpid();
};

}  // namespace

void runParallel(int n, void (*job)(void*, int), void* ctx) {
  if (n <= 1) {
    job(ctx, 0);
    return;
  }
  static Pool pool;
  pool.run(n > 255 ? 255 : n, job, ctx);
}

}  // namespace facet
