#pragma once
//! \file
//! \brief The one place isoray touches oneTBB.
//!
//! Stage code calls `parallel_for`, `parallel_reduce` and `exclusive_scan`
//! with an `ExecutionPolicy`; each has a serial branch, taken for
//! `ExecutionPolicy::Sequential`, for small inputs, and when isoray is built
//! with `ISORAY_WITH_TBB=OFF`. Nested parallel regions are wrapped in
//! `tbb::this_task_arena::isolate` so that a stage waiting on its own loop
//! never picks up an unrelated outer task.
//!
//! Output is never assembled here with locks: stages count per chunk, scan the
//! counts into offsets with `exclusive_scan` and fill disjoint ranges, which
//! keeps their output bit-identical for any thread count.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <numeric>
#include <span>
#include <utility>
#include <vector>

#ifdef ISORAY_WITH_TBB
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>
#endif

namespace isoray {

enum class ExecutionPolicy { Sequential, Parallel };

//! \brief Calls `body(begin, end)` over disjoint sub-ranges covering [0, n).
//! \param grain smallest chunk handed to one task (items).
template <class Body>
void parallel_for(ExecutionPolicy policy, std::size_t n, std::size_t grain,
                  const Body& body) {
    if (n == 0) return;
#ifdef ISORAY_WITH_TBB
    if (policy == ExecutionPolicy::Parallel && n > grain) {
        tbb::this_task_arena::isolate([&] {
            tbb::parallel_for(
                tbb::blocked_range<std::size_t>(0, n, grain == 0 ? 1 : grain),
                [&](const tbb::blocked_range<std::size_t>& r) {
                    body(r.begin(), r.end());
                });
        });
        return;
    }
#else
    (void)policy;
    (void)grain;
#endif
    body(std::size_t{0}, n);
}

//! \brief Deterministic reduction: [0, n) is cut into fixed chunks of
//! `grain` items whatever the thread count, each chunk is reduced by
//! `chunk(begin, end) -> T`, and the chunk results are combined left to right
//! with `join(T, T) -> T`. Non-associative joins (floating point sums) thus
//! give the same bits for 1 or N threads.
template <class T, class Chunk, class Join>
T parallel_reduce(ExecutionPolicy policy, std::size_t n, std::size_t grain,
                  T identity, const Chunk& chunk, const Join& join) {
    if (n == 0) return identity;
    if (grain == 0) grain = 1;
    const std::size_t n_chunks = (n + grain - 1) / grain;
    std::vector<T> partial(n_chunks, identity);
    parallel_for(policy, n_chunks, 1, [&](std::size_t b, std::size_t e) {
        for (std::size_t c = b; c < e; ++c) {
            const std::size_t lo = c * grain;
            const std::size_t hi = lo + grain < n ? lo + grain : n;
            partial[c] = chunk(lo, hi);
        }
    });
    T acc = identity;
    for (const T& p : partial) acc = join(acc, p);
    return acc;
}

//! \brief Sorts [first, last) by `less`, in parallel under
//! ExecutionPolicy::Parallel. Not stable: the result is std::sort's, the
//! same for every thread count, when no two elements compare equal, which
//! is what callers must ensure.
template <class RandomIt, class Less>
void parallel_sort(ExecutionPolicy policy, RandomIt first, RandomIt last,
                   const Less& less) {
#ifdef ISORAY_WITH_TBB
    if (policy == ExecutionPolicy::Parallel) {
        tbb::this_task_arena::isolate(
            [&] { tbb::parallel_sort(first, last, less); });
        return;
    }
#else
    (void)policy;
#endif
    std::sort(first, last, less);
}

//! \brief In-place exclusive prefix sum; returns the total.
//! Serial on purpose: it runs over per-row or per-block counts (at most a few
//! hundred thousand entries), well under 1 % of any stage's time.
template <class T>
T exclusive_scan(std::span<T> counts) {
    T running{};
    for (T& c : counts) {
        const T v = c;
        c = running;
        running += v;
    }
    return running;
}

//! \brief Runs `f()` on at most `threads` worker threads (0: as many as the
//! process allows), in an arena of its own, so the cap holds for this call
//! alone; returns what `f` returns.
template <class F>
decltype(auto) with_threads(int threads, F&& f) {
#ifdef ISORAY_WITH_TBB
    if (threads > 0) {
        tbb::task_arena arena(threads);
        return arena.execute(std::forward<F>(f));
    }
#endif
    return std::forward<F>(f)();
}

//! \brief The threads a parallel_for called here may use: the current
//! arena's, capped by any ThreadLimit (1 without TBB).
inline int available_threads() {
#ifdef ISORAY_WITH_TBB
    const std::size_t cap = tbb::global_control::active_value(
        tbb::global_control::max_allowed_parallelism);
    return int(std::min<std::size_t>(cap, std::size_t(tbb::this_task_arena::max_concurrency())));
#else
    return 1;
#endif
}

//! \brief Limits the number of worker threads while alive (0 = no limit).
class ThreadLimit {
public:
    explicit ThreadLimit(int threads) {
#ifdef ISORAY_WITH_TBB
        if (threads > 0)
            control_.emplace_back(
                std::make_unique<tbb::global_control>(
                    tbb::global_control::max_allowed_parallelism,
                    static_cast<std::size_t>(threads)));
#else
        (void)threads;
#endif
    }

private:
#ifdef ISORAY_WITH_TBB
    std::vector<std::unique_ptr<tbb::global_control>> control_;
#endif
};

}  // namespace isoray
