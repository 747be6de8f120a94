// The step's parallel loops (on the threads of core/thread_pool.h). A loop over n items is cut into
// contiguous blocks, one per thread, in order; each block writes only its own slots, and whatever
// is summed across items is summed afterwards by one thread in item order. So the results are the
// same bits for any thread count and wherever the blocks' bounds fall. Included by the core's .cpp
// files only.
#pragma once
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <exception>
#include <vector>

#include "core/thread_pool.h"

namespace facet {

// Calls fn(begin, end, block) for contiguous blocks covering [0, n), block = 0, 1, ... in
// order of begin; `blocks` receives how many there were (at most `threads`, fewer for short
// loops). An exception thrown by a block is rethrown after the loop, the first block's
// first: the one the serial loop would have thrown.
//
// `share`, when given, balances loops whose items differ in cost (a d20 pair of the manifold
// tests more edges than a d4 pair, and the pairs run in body order): block k gets the
// fraction share[k] of the items, and after the loop the shares are moved towards what
// would have made the blocks end together, from each block's measured time per item. The
// blocks stay contiguous, so each thread keeps to much the same items (and their memory) from
// one call to the next: handing small chunks to whichever thread came free balanced as well
// but cost 40 % more CPU in the manifold, the chunks' data moving between the cores.
template <class Fn>
void forBlocks(int threads, std::size_t n, Fn&& fn, int* blocks = nullptr,
               std::vector<double>* share = nullptr) {
  constexpr std::size_t kMinPerBlock = 16;  // below this a thread costs more than it saves
  const int t =
      static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(threads, n / kMinPerBlock)));
  if (t <= 1) {
    if (blocks) *blocks = 1;
    fn(std::size_t(0), n, 0);
    return;
  }
  if (share && share->size() != static_cast<std::size_t>(t)) share->assign(t, 1.0 / t);
  // The loop's bookkeeping, kept per calling thread: the step runs three loops a step, and
  // four allocations each would be work for nothing.
  thread_local std::vector<std::size_t> bound;
  thread_local std::vector<std::exception_ptr> errors;
  thread_local std::vector<double> seconds, speed;
  // Block k is [bound[k], bound[k + 1]).
  bound.assign(t + 1, n);
  bound[0] = 0;
  double cum = 0;
  for (int k = 1; k < t; ++k) {
    cum += share ? (*share)[k - 1] : 1.0 / t;
    bound[k] = std::min(n, std::max(bound[k - 1], static_cast<std::size_t>(cum * n + 0.5)));
  }
  errors.assign(t, nullptr);
  seconds.assign(t, 0.0);
  // Each block's time runs from the loop's start, not its thread's: a thread that starts
  // late gets less.
  using Clock = std::chrono::steady_clock;
  struct Loop {
    Fn& fn;
    const std::vector<std::size_t>& bound;
    std::vector<std::exception_ptr>& errors;
    std::vector<double>& seconds;
    Clock::time_point start;
  } loop{fn, bound, errors, seconds, Clock::now()};
  runParallel(
      t,
      [](void* ctx, int k) {
        Loop& l = *static_cast<Loop*>(ctx);
        try {
          l.fn(l.bound[k], l.bound[k + 1], k);
        } catch (...) {
          l.errors[k] = std::current_exception();
        }
        l.seconds[k] = std::chrono::duration<double>(Clock::now() - l.start).count();
      },
      &loop);
  if (blocks) *blocks = t;
  for (std::exception_ptr& e : errors)
    if (e) {
      const std::exception_ptr first = e;
      errors.assign(t, nullptr);  // not kept alive until the next loop
      std::rethrow_exception(first);
    }
  if (!share) return;
  // Items per second of each block; the shares that would have balanced them, half way, and
  // none below a tenth of an equal share (a thread descheduled for a moment looks slow; a
  // block left with no items would measure nothing).
  speed.assign(t, 0.0);
  double total = 0;
  for (int k = 0; k < t; ++k) {
    const double items = static_cast<double>(bound[k + 1] - bound[k]);
    if (items < 1 || seconds[k] <= 0) {  // nothing measured: start again from equal shares
      share->assign(t, 1.0 / t);
      return;
    }
    speed[k] = items / seconds[k];
    total += speed[k];
  }
  double sum = 0;
  for (int k = 0; k < t; ++k)
    sum += (*share)[k] = std::max(0.1 / t, 0.5 * (*share)[k] + 0.5 * speed[k] / total);
  for (double& s : *share) s /= sum;
}

}  // namespace facet
