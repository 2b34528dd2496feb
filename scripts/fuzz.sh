#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, clang-14, in build-fuzz) and runs
# every fuzz_* executable found there for a bounded time each, on a copy of
# its seed corpus (tests/fuzz/corpus/<target>/) so the repository is never
# modified. Fails on any crash, leak, sanitizer report, out-of-memory or
# timeout, leaving the input that caused it in build-fuzz/fuzz-work/<target>/.
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET]    (default $ISORAY_FUZZ_SECONDS or 60)
#   ISORAY_FUZZ_SEED (default 1) seeds libFuzzer's mutations;
#   ISORAY_FUZZ_TARGETS (a pattern, default fuzz_*) picks the targets.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${1:-${ISORAY_FUZZ_SECONDS:-60}}"
seed="${ISORAY_FUZZ_SEED:-1}"
build="${ISORAY_FUZZ_BUILD_DIR:-build-fuzz}"

if [[ ! -f "$build/CMakeCache.txt" ]]; then
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -DISORAY_BUILD_FUZZ=ON \
    -DISORAY_BUILD_TESTS=OFF -DISORAY_BUILD_BENCH=OFF \
    -DISORAY_BUILD_EXAMPLES=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DISORAY_WERROR=ON
fi
# The fuzz targets and what they link, not the whole tree.
fuzz_targets=()
for src in tests/fuzz/fuzz_*.cpp; do fuzz_targets+=("$(basename "$src" .cpp)"); done
cmake --build "$build" -j2 --target "${fuzz_targets[@]}"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"

shopt -s nullglob
targets=("$build"/tests/fuzz/${ISORAY_FUZZ_TARGETS:-fuzz_*})
if ((${#targets[@]} == 0)); then
  echo "fuzz: no fuzz_* executables in $build/tests/fuzz" >&2
  exit 1
fi

failed=0
for exe in "${targets[@]}"; do
  [[ -x "$exe" && -f "$exe" ]] || continue
  name="$(basename "$exe")"
  work="$build/fuzz-work/$name"
  rm -rf "$work"
  mkdir -p "$work/corpus"
  if [[ -d "tests/fuzz/corpus/$name" ]]; then
    cp -R "tests/fuzz/corpus/$name/." "$work/corpus/"
  fi
  status=0
  # A fixed seed: a run is the same input sequence every time, cut at the
  # time limit, so CI replays a prefix of what was run before landing.
  "$exe" -seed="$seed" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$work/" "$work/corpus" \
    >"$work/log" 2>&1 || status=$?
  runs="$(grep -ao 'stat::number_of_executed_units: [0-9]*' "$work/log" |
          tail -1 | grep -o '[0-9]*$' || true)"
  files=("$work/corpus"/*)
  bytes="$(du -sb "$work/corpus" | cut -f1)"
  if ((status == 0)); then
    echo "fuzz: $name ok: ${runs:-?} runs in ${seconds} s, corpus ${#files[@]} files (${bytes} bytes)"
  else
    failed=1
    echo "fuzz: $name FAILED (exit $status) after ${runs:-?} runs; log $work/log:"
    grep -E 'ERROR|SUMMARY|runtime error|Test unit written|deadly|timeout|out-of-memory' \
      "$work/log" | head -20 || true
  fi
done
exit "$failed"
