// The step's parallel loops (OpenMP). A loop over n items is cut into contiguous blocks, one
// per thread, in order; each block writes only its own slots, and whatever is summed across
// items is summed afterwards by one thread in item order. So the results are the same bits
// for any thread count and wherever the blocks' bounds fall. Included by the core's .cpp
// files only (they are built with OpenMP).
#pragma once
#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <exception>
#include <vector>

namespace facet {

// Calls fn(begin, end, block) for contiguous blocks covering [0, n), block = 0, 1, ... in
// order of begin; `blocks` receives how many there were (at most `threads`, fewer for short
// loops). An exception thrown by a block is rethrown after the loop, the first block's
// first: the one the serial loop would have thrown.
//
// `share`, when given, balances loops whose items differ in cost (a d20 pair of the manifold
// tests more edges than a d4 pair, and the pairs run in body order): block k gets the
// fraction share[k] of the items, and after the loop the shares are moved towards what
// would have made the blocks take equal times, from each block's measured time per item. The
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
  // Block k is [bound[k], bound[k + 1]).
  std::vector<std::size_t> bound(t + 1, n);
  bound[0] = 0;
  double cum = 0;
  for (int k = 1; k < t; ++k) {
    cum += share ? (*share)[k - 1] : 1.0 / t;
    bound[k] = std::min(n, std::max(bound[k - 1], static_cast<std::size_t>(cum * n + 0.5)));
  }
  std::vector<std::exception_ptr> errors(t);
  std::vector<double> seconds(t, 0.0);
  int used = t;
#pragma omp parallel num_threads(t)
  {
    const int nt = omp_get_num_threads();
    const int k = omp_get_thread_num();
    if (k == 0) used = nt;
    const double start = omp_get_wtime();
    // Fewer threads than asked for: equal blocks of what there are.
    const std::size_t begin = nt == t ? bound[k] : n * k / nt;
    const std::size_t end = nt == t ? bound[k + 1] : n * (k + 1) / nt;
    try {
      fn(begin, end, k);
    } catch (...) {
      errors[k] = std::current_exception();
    }
    seconds[k] = omp_get_wtime() - start;
  }
  if (blocks) *blocks = used;
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  if (!share || used != t) return;
  // Items per second of each block; the shares that would have balanced them, half way.
  std::vector<double> speed(t);
  double total = 0;
  for (int k = 0; k < t; ++k) {
    const double items = static_cast<double>(bound[k + 1] - bound[k]);
    if (items < 1 || seconds[k] <= 0) return;  // nothing measured: keep the shares
    speed[k] = items / seconds[k];
    total += speed[k];
  }
  for (int k = 0; k < t; ++k) (*share)[k] = 0.5 * (*share)[k] + 0.5 * speed[k] / total;
}

}  // namespace facet
