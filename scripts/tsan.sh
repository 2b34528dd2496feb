#!/usr/bin/env bash
# ThreadSanitizer job: builds isoray with -fsanitize=thread against a oneTBB
# built with it too (Debian's libtbb is not, so TSan would not see TBB's own
# synchronisation), then runs the unit tests with ISORAY_TEST_THREADS=2, and
# the thread-count tests again with =4 (tests/support/test_main.cpp runs them
# in an arena of that many threads). Exits non-zero on a failing test or on
# any TSan report.
#
#   scripts/tsan.sh            build dir build-tsan, TBB in build-tsan/tbb
#   ISORAY_TSAN_BUILD=DIR      another build dir
#   ISORAY_TSAN_TBB=DIR        where the TSan oneTBB is (or is to be) installed,
#                              e.g. outside the build dir to keep it across runs
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build=$(realpath -m "${ISORAY_TSAN_BUILD:-build-tsan}")
tbb_prefix=$(realpath -m "${ISORAY_TSAN_TBB:-$build/tbb/install}")
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi

# Debian's source entries mirror its binary ones; without them `apt-get
# source` finds nothing.
ensure_deb_src() {
  if apt-get source --print-uris -qq onetbb >/dev/null 2>&1; then return; fi
  local list=/etc/apt/sources.list.d/isoray-deb-src.sources
  if [[ -f /etc/apt/sources.list.d/debian.sources ]]; then
    sed 's/^Types: deb$/Types: deb-src/' /etc/apt/sources.list.d/debian.sources |
      $SUDO tee "$list" >/dev/null
  else
    list=/etc/apt/sources.list.d/isoray-deb-src.list
    sed -n 's/^deb /deb-src /p' /etc/apt/sources.list | $SUDO tee "$list" >/dev/null
  fi
  echo "tsan: added $list"
  $SUDO apt-get update -qq
}

# oneTBB from Debian's source package, the version of the installed
# libtbb-dev, built with -fsanitize=thread: the tbb library only (isoray uses
# neither tbbmalloc nor tbbbind).
build_tbb() {
  local work=$build/tbb
  local version
  version=$(dpkg-query -W -f='${source:Version}' libtbb-dev)
  ensure_deb_src
  rm -rf "$work/src" "$work/build"
  mkdir -p "$work/src"
  (cd "$work/src" && apt-get source -qq "onetbb=$version")
  local src
  src=$(find "$work/src" -mindepth 1 -maxdepth 1 -type d -name 'onetbb-*')
  cmake -S "$src" -B "$work/build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBB_STRICT=OFF \
    -DTBBMALLOC_BUILD=OFF -DTBB_ENABLE_IPO=OFF \
    -DTBB_DISABLE_HWLOC_AUTOMATIC_SEARCH=ON \
    -DCMAKE_INSTALL_PREFIX="$tbb_prefix" >"$work/configure.log"
  # Its -Wtsan warnings (atomic_thread_fence is not instrumented) are known
  # upstream and need no attention here: the log keeps them.
  cmake --build "$work/build" -j2 --target tbb >"$work/build.log" 2>&1 ||
    { tail -50 "$work/build.log"; exit 1; }
  cmake --install "$work/build" >/dev/null
}

start=$SECONDS
if [[ ! -f $tbb_prefix/lib/cmake/TBB/TBBConfig.cmake ]]; then
  echo "tsan: building oneTBB with -fsanitize=thread into $tbb_prefix"
  build_tbb
  echo "tsan: oneTBB built in $((SECONDS - start)) s"
fi

# Without the CLI and example apps: their parallel work is the engine's
# (extract, the chunked mesher), run under TSan in the engine's own suites,
# and GDAL and OSMesa (llvmpipe's threads) are not built with TSan; the
# AddressSanitizer job builds and runs them.
# Optimised, as TSan at -O0 makes the parallel tests several times slower,
# with assertions on (Debug does not define NDEBUG) and line tables for the
# reports. Not -O1: GCC 12 miscompiles the Marching Cubes table builder at
# -O1 -fsanitize=thread (every case fails its loop check; -O0 and -O2 do not).
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS_DEBUG="-O2 -g1" -DISORAY_SANITIZE_THREAD=ON \
  -DISORAY_WERROR=ON -DISORAY_BUILD_BENCH=OFF -DISORAY_BUILD_SLOW_TESTS=OFF \
  -DISORAY_BUILD_EXAMPLES=OFF -DISORAY_WITH_MPI=OFF \
  -DCMAKE_PREFIX_PATH="$tbb_prefix" -DTBB_DIR="$tbb_prefix/lib/cmake/TBB" \
  >/dev/null
cmake --build "$build" -j2
echo "tsan: built in $((SECONDS - start)) s"

# A test binary that loaded Debian's libtbb would make the run meaningless.
# (ldd's output is read whole: `ldd | grep -q` fails under pipefail when
# grep exits at its match and ldd then dies writing to the closed pipe.)
libs=$(ldd "$build/tests/parallel_test")
if ! grep -q "$tbb_prefix/lib/libtbb" <<< "$libs"; then
  echo "tsan: parallel_test does not load $tbb_prefix's libtbb:" >&2
  echo "$libs" >&2
  exit 1
fi

# Test binaries whose code under test runs no parallel stage: TSan has
# nothing to find in them, and their oracle checks are its costliest runs.
serial_binaries=(classify_cell_test place_points_test cell_census_test
  solve_cubic_test marching_cubes_table_test trilinear_topology_test
  place_cell_vertices_test simplify_mesh_test remove_small_components_test
  remove_small_handles_test)
# Tests of parallel stages whose time goes to serial checks of big meshes:
# the other tests run the same stages, at the same thread counts.
heavy_tests=(
  DualContour.RealVolumesAreCleanAndExact
  DualContour.RandomBorderedFieldsAreClosedManifoldsGluedAsClassified
  DualContour.TiesAtSampleValuesStayClosedCleanManifolds
  RefineOctree.EqualsABuildWithTheSplitLeavesForced
  AdaptiveContour.AnalyticFieldsKeepUniformTopologyAtEveryTolerance
  AdaptiveContour.TwoSidedDistanceStaysWithinTolerance
  AdaptiveEmbedded.AnalyticSurfacesHaveNoCrossingFacesOpenOrClosed
  Ties.WrittenMeshesHoldNoDegenerateFace
  Ties.NearCriticalIsovaluesGiveCleanClosedManifoldsWithTheirTopology
  # extract against each per-method call over every option: the calls run
  # under TSan in their own suites and in Extract's thread-count test.
  Extract.EveryMethodAndOptionGivesThePerMethodMeshBitForBit
  # hundreds of small regions, each the uniform mesher on a small copy:
  # MeshRegion's thread-count test runs the region path under TSan.
  MeshRegion.RandomPartitionsStitchToTheWholeMesh
  # its time goes to remeshing every brick afresh as the oracle; the
  # chunked mesher's parallel path runs in its other tests.
  ChunkedMesher.RandomEditsKeepTheWholeMeshAndReportTheChangedBricks
  # every small grid meshed whole, as a forest and as partitions, each the
  # oracle of the others: AdaptiveRegion's thread-count test runs the same
  # paths under TSan.
  AdaptiveRegion.SmallGridsMatchTheUniformMeshTheForestAndTheirPartitions
)
suites=$(for b in "${serial_binaries[@]}"; do
  bin=$(find "$build/tests" -name "$b" -type f -perm -u+x -print -quit)
  "$bin" --gtest_list_tests | sed -n 's/^\([A-Za-z0-9_/]*\)\.$/\1/p'
done | sort -u | paste -sd'|')
heavy=$(printf '%s\n' "${heavy_tests[@]}" | sed 's/\./\\./' | paste -sd'|')
exclude="^((${suites})\\..*|${heavy})\$"

# Reports go to files as well as failing the test (halt_on_error): a report
# from a process whose exit status a test does not check still fails the job.
logs=$build/tsan-logs
# atexit_sleep_ms=0: TSan otherwise waits a second at every exit that leaves
# threads (TBB's workers) running, once per test process.
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:atexit_sleep_ms=0:suppressions=$root/scripts/tsan.supp:log_path=$logs/tsan"
status=0
# Every unit test at 2 threads; at 4, the tests that compare thread counts
# or the parallel and sequential paths (the rest would repeat the 2-thread
# pass, at a third of the CI's time).
thread_tests='AnyThreadCount|ThreadCounts|SequentialAndParallel|ParallelAndSequential|^Parallel[.]'
for threads in 2 4; do
  rm -rf "$logs"
  mkdir -p "$logs"
  echo "tsan: unit tests at ISORAY_TEST_THREADS=$threads"
  only=()
  [ "$threads" = 4 ] && only=(-R "$thread_tests")
  ISORAY_TEST_THREADS=$threads \
    ctest --test-dir "$build" --output-on-failure -j2 -L unit -E "$exclude" "${only[@]}" ||
    status=1
  if compgen -G "$logs/tsan*" >/dev/null; then
    echo "tsan: ThreadSanitizer reports at $threads threads:" >&2
    cat "$logs"/tsan* >&2
    status=1
  fi
  echo "tsan: $threads threads done at $((SECONDS - start)) s"
done
exit $status
