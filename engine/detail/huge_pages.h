#pragma once
//! \file
//! \brief Large buffers backed by transparent huge pages where the kernel
//! offers them on request (Linux THP mode `madvise`, Debian's default).
//!
//! Why: the first write to each 4 KiB page of a fresh buffer is a page
//! fault. On the 2-core VM the benchmarks run on, a fault costs ~11 µs
//! (200 MiB touched in 560 ms; with 2 MiB pages in 12–90 ms), and the
//! uniform mesher's buffers for a 256³ field (active cells, vertices,
//! faces) took ~50 k faults, a quarter of its run time. Advising the
//! buffer before its first write lets the kernel map it in 2 MiB pages.
//! The advice changes neither contents nor layout: where it is refused
//! (other systems, THP `never`, small buffers) nothing else happens.

#include <cstddef>
#include <cstdint>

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

//! `v.resize(n)`, with the new buffer advised for huge pages before the
//! resize writes it. Only a buffer allocated here is advised: an empty `v`
//! growing past its capacity (the case of every caller: output arrays
//! sized once from a prefix sum).
template <class Vector>
void resize_on_huge_pages(Vector& v, std::size_t n) {
    if (v.empty() && n > v.capacity()) {
        v.reserve(n);
        advise_huge_pages(v.data(), n * sizeof(typename Vector::value_type));
    }
    v.resize(n);
}

}  // namespace isoray::detail
