// The step's parallel loops (OpenMP). A loop over n items is cut into contiguous blocks, one
// per thread, in order; each block writes only its own slots, and whatever is summed across
// items is summed afterwards by one thread in item order. So the results are the same bits
// for any thread count. Included by the core's .cpp files only (they are built with OpenMP).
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
template <class Fn>
void forBlocks(int threads, std::size_t n, Fn&& fn, int* blocks = nullptr) {
  constexpr std::size_t kMinPerBlock = 16;  // below this a thread costs more than it saves
  const int t =
      static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(threads, n / kMinPerBlock)));
  if (t <= 1) {
    if (blocks) *blocks = 1;
    fn(std::size_t(0), n, 0);
    return;
  }
  std::vector<std::exception_ptr> errors(t);
  int used = t;
#pragma omp parallel num_threads(t)
  {
    const int nt = omp_get_num_threads();
    const int k = omp_get_thread_num();
    if (k == 0) used = nt;
    const std::size_t begin = n * k / nt, end = n * (k + 1) / nt;
    try {
      fn(begin, end, k);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  }
  if (blocks) *blocks = used;
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace facet
