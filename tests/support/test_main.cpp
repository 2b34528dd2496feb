// The GoogleTest main of every isoray test binary.
//
// With ISORAY_TEST_THREADS=N set, every test runs inside a oneTBB arena of N
// slots with N threads allowed, so that the parallel stages can be run (under
// ThreadSanitizer, say) at more threads than the machine has cores: TBB's
// default arena has one slot per core. Unset, the tests run in TBB's default
// arena as before.

#include <gtest/gtest.h>

#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#ifdef ISORAY_WITH_TBB
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <thread>
#endif

namespace {

// The positive thread count in ISORAY_TEST_THREADS, 0 when unset or empty,
// -1 when it is not a positive integer.
int requested_threads() {
    const char* env = std::getenv("ISORAY_TEST_THREADS");
    if (!env || !*env) return 0;
    const std::string_view s(env);
    int n = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), n);
    if (ec != std::errc{} || end != s.data() + s.size() || n <= 0) return -1;
    return n;
}

#ifdef ISORAY_WITH_TBB
// True when `threads` distinct threads of the current arena run at once:
// each of `threads` one-item tasks waits for all of them to have started,
// which no thread can do twice, so fewer threads leave the count short.
bool arena_runs_threads(int threads) {
    std::atomic<int> arrived{0};
    std::atomic<bool> short_of_threads{false};
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::seconds(30);
    tbb::parallel_for(
        tbb::blocked_range<int>(0, threads, 1),
        [&](const tbb::blocked_range<int>&) {
            arrived.fetch_add(1);
            while (arrived.load() < threads) {
                if (std::chrono::steady_clock::now() > deadline) {
                    short_of_threads.store(true);
                    return;
                }
                std::this_thread::yield();
            }
        },
        tbb::simple_partitioner{});
    return !short_of_threads.load();
}
#endif

}  // namespace

int main(int argc, char** argv) {
    testing::InitGoogleTest(&argc, argv);
    const int threads = requested_threads();
    if (threads < 0) {
        std::fprintf(stderr,
                     "ISORAY_TEST_THREADS must be a positive integer, not "
                     "'%s'\n",
                     std::getenv("ISORAY_TEST_THREADS"));
        return 2;
    }
    if (threads == 0) return RUN_ALL_TESTS();
#ifdef ISORAY_WITH_TBB
    const tbb::global_control allow(
        tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    tbb::task_arena arena(threads);
    return arena.execute([threads] {
        if (!arena_runs_threads(threads)) {
            std::fprintf(stderr,
                         "ISORAY_TEST_THREADS=%d: the arena never ran %d "
                         "threads at once\n",
                         threads, threads);
            return 2;
        }
        return RUN_ALL_TESTS();
    });
#else
    std::fprintf(stderr,
                 "ISORAY_TEST_THREADS is set but isoray is built without "
                 "oneTBB: the tests run on one thread\n");
    return RUN_ALL_TESTS();
#endif
}
