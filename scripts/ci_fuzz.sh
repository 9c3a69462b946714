#!/usr/bin/env bash
# Build the libFuzzer target (fuzz/, clang, ASan/UBSan) and give it a bounded run from the seed
# corpus: the shipped cases and tests/hostile/. Fails on a crash, a sanitizer report, an uncaught
# exception, a slow input (-timeout) or runaway memory (-rss_limit_mb). Findings are written to
# ${FUZZ_ARTIFACTS:-build-fuzz/artifacts}/.
#   FUZZ_SECONDS (default 60), FUZZ_JOBS (default 1), BUILD_DIR (default build-fuzz)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build-fuzz}
SECONDS_TOTAL=${FUZZ_SECONDS:-60}
ARTIFACTS=${FUZZ_ARTIFACTS:-$BUILD_DIR/artifacts}
CXX=clang++ CC=clang cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROTOROPT_FUZZ=ON \
  -DBUILD_TESTING=OFF -DROTOROPT_BENCHMARKS=OFF >/dev/null
cmake --build "$BUILD_DIR" --target fuzz_case -j"$(nproc)"

# A working corpus seeded from the shipped and hostile cases (the seeds themselves stay untouched).
CORPUS="$BUILD_DIR/corpus"
mkdir -p "$CORPUS" "$ARTIFACTS"
cp cases/*.toml tests/hostile/*.toml "$CORPUS"/
# Never more memory than 2 GiB per input, never more than 10 s per input.
"$BUILD_DIR/fuzz/fuzz_case" "$CORPUS" -max_total_time="$SECONDS_TOTAL" -timeout=10 -rss_limit_mb=2048 \
  -max_len=65536 -dict=fuzz/toml.dict -artifact_prefix="$ARTIFACTS/" -print_final_stats=1
