// The threads of the step's parallel loops (core/parallel.h): a pool of workers kept for the
// process. A waiting thread spins for up to 20 us, then sleeps: the step calls a parallel
// loop every few tens to hundreds of microseconds, and a worker asleep between them is woken
// late (tens of microseconds in a VM, measured as 0.033 ms a step, 8 % of the dice scene's),
// while one that spins long, or keeps yielding its core, halts runs that share the cores
// (README, *Speed*).
#pragma once

namespace facet {

// Calls job(ctx, k) for k = 0 .. n - 1 at once, k = 0 on the calling thread and the others on
// the pool's workers (started when first needed). Returns when every call has returned; job
// must not throw. One caller at a time (the pool is the process's), and not reentrant: job
// must not call runParallel.
void runParallel(int n, void (*job)(void* ctx, int k), void* ctx);

}  // namespace facet
