#!/usr/bin/env bash
# The tests that run the step on several threads, built with ThreadSanitizer (-O1): any data
# race it sees fails the run. About 10 minutes on 2 cores (the build 4 of them).
#   [threads]    the thread pool, the tuner, the thread-count tests (but the forked child:
#                ThreadSanitizer cannot start threads after a fork, and says so)
#   [coherence]  the heap against full enumeration, on the default two threads
#   and the restart test, which failed once in about twelve suites (2026-12-24) and passed
#   300 repeats since.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFACET_PYTHON=OFF \
  -DCMAKE_CXX_FLAGS="-fsanitize=thread -O1 -g" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread"
cmake --build build-tsan -j"$(nproc)" --target facet_tests
export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1
cd build-tsan
./facet_tests "[threads]~*forked child*"
./facet_tests "[coherence]"
./facet_tests "a run restarted from its snapshot continues bit for bit"
echo "tsan: no data race reported"
