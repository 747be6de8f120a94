// How many threads the step's parallel loops use (Options::threads, `--threads`, the scene's
// `threads`). The loops themselves are in core/parallel.h.
#pragma once

namespace facet {

int availableThreads();  // the machine's cores (at least 1)
// `requested` if > 0; for 0, OMP_NUM_THREADS when set, else every core.
int resolveThreads(int requested);

}  // namespace facet
