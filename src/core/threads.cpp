#include "core/threads.h"

#include <cstdlib>
#include <thread>

namespace facet {

int availableThreads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n > 0 ? static_cast<int>(n) : 1;
}

int resolveThreads(int requested) {
  if (requested > 0) return requested;
  // The OpenMP convention: OMP_NUM_THREADS, when set, says how many threads a program uses
  // (a test runner or a batch job running several programs at once sets it to 1).
  if (const char* env = std::getenv("OMP_NUM_THREADS")) {
    const int n = std::atoi(env);
    if (n > 0) return n;
  }
  return availableThreads();
}

}  // namespace facet
