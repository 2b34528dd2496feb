#pragma once
//! \file
//! \brief Large buffers backed by transparent huge pages where the kernel
//! offers them on request (Linux THP mode `madvise`, as on the benchmark
//! VM; with `always` they come anyway).
//!
//! Why: the first write to each 4 KiB page of a fresh buffer is a page
//! fault, and on the benchmark VM faults cost more than much of the work
//! done on those pages; 2 MiB pages take one fault each instead of 512
//! (figures in docs/performance.md, "Small costs behind code choices").
//! The advice changes neither contents nor layout: where it is refused
//! (other systems, THP `never`, small buffers) nothing else happens.

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <utility>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace isoray::detail {

//! Size of a transparent huge page (x86-64 and 4 KiB-granule arm64), bytes.
inline constexpr std::size_t kHugePageBytes = std::size_t(2) << 20;

//! Asks for huge pages on the 2 MiB-aligned part of [p, p + bytes). Call it
//! before the range is first written; already-backed pages stay as they
//! are. Advice only: a refusal is not an error.
inline void advise_huge_pages(const void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    const auto begin = reinterpret_cast<std::uintptr_t>(p);
    const std::uintptr_t first =
        (begin + kHugePageBytes - 1) & ~std::uintptr_t(kHugePageBytes - 1);
    const std::uintptr_t last =
        (begin + bytes) & ~std::uintptr_t(kHugePageBytes - 1);
    if (p == nullptr || last <= first) return;
    (void)madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
    (void)p;
    (void)bytes;
#endif
}

//! `v.reserve(n)`; when that needs a larger buffer, the buffer is
//! allocated here and advised for huge pages before anything is written to
//! it (the elements already in `v` are moved over first). Later `assign`,
//! `resize` or `push_back` within the capacity write to the advised buffer.
template <class Vector>
void reserve_on_huge_pages(Vector& v, std::size_t n) {
    if (n <= v.capacity()) return;
    Vector grown;
    grown.reserve(n);
    advise_huge_pages(grown.data(), n * sizeof(typename Vector::value_type));
    grown.insert(grown.end(), std::make_move_iterator(v.begin()),
                 std::make_move_iterator(v.end()));
    v = std::move(grown);
}

//! `v.resize(n)` into a buffer advised as by reserve_on_huge_pages.
template <class Vector>
void resize_on_huge_pages(Vector& v, std::size_t n) {
    reserve_on_huge_pages(v, n);
    v.resize(n);
}

//! `v.assign(n, x)` into a buffer advised as by reserve_on_huge_pages.
template <class Vector>
void assign_on_huge_pages(Vector& v, std::size_t n,
                          const typename Vector::value_type& x) {
    v.clear();
    reserve_on_huge_pages(v, n);
    v.assign(n, x);
}

}  // namespace isoray::detail
