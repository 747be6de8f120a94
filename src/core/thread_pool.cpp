#include "core/thread_pool.h"

#include <sys/resource.h>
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

// How long a waiting thread spins before it sleeps. With the cores to itself, a step's loops
// come every few tens to hundreds of microseconds, and a worker that spins through the gaps
// is never woken late; when another program wants the cores (this process's threads are
// preempted: its involuntary context switches grow), a spinning thread holds a core that
// program needs, and a short spin before sleeping covers only the short gaps. Yielding the
// core instead of sleeping measured worst of all beside other programs (README, *Speed*).
constexpr auto kSpinAlone = std::chrono::microseconds(300);
constexpr auto kSpinShared = std::chrono::microseconds(20);
constexpr auto kLook = std::chrono::milliseconds(100);  // how often the caller looks
std::atomic<int64_t> spin_ns{std::chrono::nanoseconds(kSpinShared).count()};

// Every kLook, from the caller's thread: the spin for the next kLook, long unless this
// process was preempted more than a few times in the last one.
void chooseSpin() {
  static Clock::time_point next = Clock::now();
  static long last = -1;
  const Clock::time_point now = Clock::now();
  if (now < next) return;
  next = now + kLook;
  rusage u;
  if (getrusage(RUSAGE_SELF, &u) != 0) return;
  const bool alone = last >= 0 && u.ru_nivcsw - last <= 3;
  last = u.ru_nivcsw;
  spin_ns.store(std::chrono::nanoseconds(alone ? kSpinAlone : kSpinShared).count(),
                std::memory_order_relaxed);
}

// Spins until done() holds or the spin has passed; whether it holds.
template <class Done>
bool spinFor(Done&& done) {
  for (int i = 0; i < 64; ++i) {
    if (done()) return true;
    cpuRelax();
  }
  const Clock::time_point until =
      Clock::now() + std::chrono::nanoseconds(spin_ns.load(std::memory_order_relaxed));
  while (Clock::now() < until) {
    for (int i = 0; i < 64; ++i) {
      if (done()) return true;
      cpuRelax();
    }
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
      new (&done_) std::condition_variable();
      sleepers_ = 0;
      caller_waits_ = false;
      pid_ = getpid();
    }
    // A new worker starts from the last loop published, so that it waits for the next one
    // (it must not take that one, whose job is gone, for new).
    const uint64_t last = loop_.load(std::memory_order_relaxed) >> 8;
    while (static_cast<int>(workers_.size()) < n - 1) {
      const int k = static_cast<int>(workers_.size()) + 1;
      workers_.emplace_back([this, k, last] { work(k, last); });
    }
    chooseSpin();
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
    // The others finish about when this one does (the loops balance their blocks).
    auto finished = [&] { return pending_.load(std::memory_order_acquire) == 0; };
    if (!spinFor(finished)) {
      std::unique_lock<std::mutex> lock(mutex_);
      caller_waits_ = true;
      done_.wait(lock, finished);
      caller_waits_ = false;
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
      if (!spinFor(fresh)) {
        std::unique_lock<std::mutex> lock(mutex_);
        ++sleepers_;
        wake_.wait(lock, [&] { return stop_ || fresh(); });
        --sleepers_;
        if (stop_) return;
      }
      seen = word >> 8;
      if (k < static_cast<int>(word & 0xFF)) {
        job_(ctx_, k);
        if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {  // the last one
          std::lock_guard<std::mutex> lock(mutex_);
          if (caller_waits_) done_.notify_one();
        }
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
  std::condition_variable wake_, done_;  // workers wait on wake_, the caller on done_
  int sleepers_ = 0;
  bool caller_waits_ = false;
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
