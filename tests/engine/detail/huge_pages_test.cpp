// Huge-page advice for large buffers: it must never change what a resize
// does, and where the kernel's THP mode honours the advice, the buffer is
// really mapped in huge pages (the reason the advice exists).
#include "engine/detail/huge_pages.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

namespace isoray {
namespace {

TEST(HugePages, ResizeGivesTheSameElementsAsPlainResize) {
    using Triangle = std::array<std::uint32_t, 3>;
    for (std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(4097),
                          detail::kHugePageBytes / sizeof(Triangle) + 1,
                          5 * detail::kHugePageBytes / sizeof(Triangle)}) {
        std::vector<Triangle> advised, plain;
        detail::resize_on_huge_pages(advised, n);
        plain.resize(n);
        EXPECT_EQ(advised, plain) << n;
        EXPECT_EQ(advised.size(), n);
    }
}

TEST(HugePages, ResizeOfANonEmptyVectorKeepsItsElements) {
    std::vector<int> v(1000);
    std::iota(v.begin(), v.end(), 0);
    const std::size_t n = 3 * detail::kHugePageBytes / sizeof(int);
    detail::resize_on_huge_pages(v, n);
    ASSERT_EQ(v.size(), n);
    for (int i = 0; i < 1000; ++i) ASSERT_EQ(v[std::size_t(i)], i);
    for (std::size_t i = 1000; i < n; ++i) ASSERT_EQ(v[i], 0);
    // Shrinking is a plain resize too.
    detail::resize_on_huge_pages(v, 10);
    EXPECT_EQ(v.size(), 10u);
    EXPECT_EQ(v[9], 9);
}

TEST(HugePages, AssignAndReserveAreThePlainOnes) {
    const std::size_t n = 2 * detail::kHugePageBytes / sizeof(std::uint32_t) + 5;
    std::vector<std::uint32_t> v(17, 3), plain;
    detail::assign_on_huge_pages(v, n, 0xffffffffu);
    plain.assign(n, 0xffffffffu);
    EXPECT_EQ(v, plain);
    detail::assign_on_huge_pages(v, 4, 7u);  // within the capacity
    EXPECT_EQ(v, std::vector<std::uint32_t>(4, 7u));
    std::vector<int> r(5);
    std::iota(r.begin(), r.end(), 1);
    detail::reserve_on_huge_pages(r, n);
    EXPECT_GE(r.capacity(), n);
    EXPECT_EQ(r, (std::vector<int>{1, 2, 3, 4, 5}));
}

TEST(HugePages, AdviceOnEmptyOrUnalignedRangesIsHarmless) {
    detail::advise_huge_pages(nullptr, 0);
    detail::advise_huge_pages(nullptr, detail::kHugePageBytes * 4);
    std::vector<char> small(100, 'x');
    detail::advise_huge_pages(small.data(), small.size());
    std::vector<char> odd(detail::kHugePageBytes + 3, 'y');
    detail::advise_huge_pages(odd.data() + 1, odd.size() - 1);
    EXPECT_EQ(small[99], 'x');
    EXPECT_EQ(odd.back(), 'y');
}

#if defined(__linux__)
// The THP mode in brackets, e.g. "madvise" from "always [madvise] never".
std::string thp_mode() {
    std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string line;
    if (!std::getline(in, line)) return "";
    const auto a = line.find('['), b = line.find(']');
    return a == std::string::npos || b == std::string::npos
               ? ""
               : line.substr(a + 1, b - a - 1);
}

// AnonHugePages (kB) of the mapping of /proc/self/smaps that contains p.
long anon_huge_kb_of_mapping(const void* p) {
    const auto at = reinterpret_cast<std::uintptr_t>(p);
    std::ifstream in("/proc/self/smaps");
    std::string line;
    bool inside = false;
    while (std::getline(in, line)) {
        std::uintptr_t lo = 0, hi = 0;
        char dash = 0;
        std::istringstream head(line);
        if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
            inside = lo <= at && at < hi;
            continue;
        }
        if (inside && line.rfind("AnonHugePages:", 0) == 0)
            return std::stol(line.substr(14));
    }
    return -1;
}

TEST(HugePages, AdvisedBufferIsMappedInHugePagesWhereTheKernelAllowsIt) {
    const std::string mode = thp_mode();
    if (mode != "madvise" && mode != "always")
        GTEST_SKIP() << "transparent huge pages are '" << mode << "' here";
    const std::size_t n = 32 * detail::kHugePageBytes / sizeof(std::uint64_t);
    // From empty, and growing a vector that already holds elements (the
    // triangle array when quads are split after the box triangles).
    for (std::size_t start : {std::size_t(0), std::size_t(1000)}) {
        std::vector<std::uint64_t> v(start, 7);
        detail::resize_on_huge_pages(v, n);
        const long kb = anon_huge_kb_of_mapping(v.data() + v.size() / 2);
        ASSERT_GE(kb, 0) << "buffer not found in /proc/self/smaps";
        EXPECT_GT(kb, 0) << "no huge pages in an advised 64 MiB buffer, start " << start;
    }
}
#endif

}  // namespace
}  // namespace isoray
