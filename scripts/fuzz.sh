#!/usr/bin/env bash
# Fuzzes the scene reader, the mesh loader (PLY) and the snapshot reader with libFuzzer
# (clang, AddressSanitizer and UndefinedBehaviorSanitizer), SECONDS each (default 60),
# from seed corpora of the repository's own files. A crash, hang (10 s an input) or
# sanitizer report stops it with exit 1 and leaves the input in build-fuzz/crashes/: make
# it a test (tests/test_bad_input.cpp, tests/test_shapes.cpp) once fixed.
# The fuzzer's seed is FUZZ_SEED (default 1), so that CI explores the same inputs on every
# run (the same mutations in the same order, as far as libFuzzer is deterministic): a
# crash CI could meet in 20 s, `FUZZ_SEED=1 bash scripts/fuzz.sh 300` meets first. Other
# seeds explore elsewhere.
# Usage: [FUZZ_SEED=N] bash scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${1:-60}
FUZZ_SEED=${FUZZ_SEED:-1}
bash scripts/install-deps.sh
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS_DEBUG="-O1" -DFACET_FUZZ=ON -DFACET_RENDER=OFF -DFACET_BUILD_TESTS=OFF
cmake --build build-fuzz -j"$(nproc)" --target fuzz_scene fuzz_mesh fuzz_snapshot facet
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
work=build-fuzz/corpus
rm -rf "$work" && mkdir -p "$work"/{scene,mesh,snapshot} build-fuzz/crashes
cp scenes/*.toml tests/data/*.toml "$work/scene/"
cp tests/fuzz/corpus_ply/*.ply "$work/mesh/"
# Snapshot seeds: what a short run of the drop scene writes.
./build-fuzz/facet run scenes/calibration_drop_d6.toml --out build-fuzz/seedrun --replace \
  --quiet --set run.duration=0.002
cp build-fuzz/seedrun/final.facet "$work/snapshot/"
status=0
for target in scene mesh snapshot; do
  echo "fuzz_$target: $SECONDS_EACH s, seed $FUZZ_SEED"
  if ! ./build-fuzz/fuzz_$target "$work/$target" -max_total_time="$SECONDS_EACH" -seed="$FUZZ_SEED" -timeout=10 \
      -rss_limit_mb=4096 -max_len=65536 -artifact_prefix=build-fuzz/crashes/$target- \
      -print_final_stats=1 2>build-fuzz/fuzz_$target.log; then
    echo "fuzz_$target FAILED: see build-fuzz/fuzz_$target.log and build-fuzz/crashes/"
    tail -40 build-fuzz/fuzz_$target.log
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::new_units_added" build-fuzz/fuzz_$target.log
  fi
done
exit $status
