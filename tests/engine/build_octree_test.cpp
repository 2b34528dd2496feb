// FineSurface's Morton bucket table answers every lookup exactly as a
// std::lower_bound over all of `cells` would.

#include "engine/build_octree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "octree/cell_key.h"
#include "octree/morton.h"

namespace isoray {
namespace {

// Fine cells at `count` random positions of a 2^depth grid (sorted by code,
// as index_fine_surface leaves them), clustered in a slab when `slab` so
// some buckets are full and most are empty, as a surface leaves them.
FineSurface random_surface(int depth, std::size_t count, bool slab,
                           std::mt19937_64& rng) {
    FineSurface s;
    const std::uint32_t side = std::uint32_t{1} << depth;
    s.box = octree::make_root_box({side, side, side});
    std::uniform_int_distribution<std::uint32_t> coord(0, side - 1);
    const std::uint32_t z_slab = coord(rng);
    for (std::size_t i = 0; i < count; ++i) {
        FineCell c;
        c.x = coord(rng);
        c.y = coord(rng);
        c.z = slab ? z_slab : coord(rng);
        c.code = octree::morton_encode(c.x, c.y, c.z);
        s.cells.push_back(c);
    }
    std::sort(s.cells.begin(), s.cells.end(),
              [](const FineCell& a, const FineCell& b) { return a.code < b.code; });
    s.index_codes();
    return s;
}

std::size_t brute_lower_bound(const FineSurface& s, std::uint64_t code) {
    return std::size_t(
        std::lower_bound(s.cells.begin(), s.cells.end(), code,
                         [](const FineCell& c, std::uint64_t x) {
                             return c.code < x;
                         }) -
        s.cells.begin());
}

TEST(FineSurfaceCodeIndex, LookupsEqualLowerBoundOverAllCells) {
    std::mt19937_64 rng(7);
    for (int depth : {0, 1, 3, 5, 8})
        for (std::size_t count : {0, 1, 5, 100, 3000})
            for (bool slab : {false, true}) {
                SCOPED_TRACE(testing::Message() << "depth " << depth << ", "
                                                << count << " cells, slab "
                                                << slab);
                const FineSurface s = random_surface(depth, count, slab, rng);
                ASSERT_LE(s.prefix_level, depth);
                ASSERT_EQ(s.prefix_start.size(),
                          (std::size_t{1} << (3 * s.prefix_level)) + 1);
                const std::uint64_t end = octree::finest_cell_count(
                    octree::CellKey{0, {0, 0, 0}}, depth);
                // Every key of every level, through cells_in.
                std::uniform_int_distribution<std::uint32_t> any;
                for (int level = 0; level <= depth; ++level)
                    for (int trial = 0; trial < 200; ++trial) {
                        const std::uint32_t mask =
                            (std::uint32_t{1} << level) - 1;
                        const octree::CellKey key{
                            std::uint8_t(level),
                            {any(rng) & mask, any(rng) & mask,
                             any(rng) & mask}};
                        const std::uint64_t c0 = octree::finest_code(key, depth);
                        const std::uint64_t c1 =
                            c0 + octree::finest_cell_count(key, depth);
                        const auto [b, e] = s.cells_in(key);
                        ASSERT_EQ(b, brute_lower_bound(s, c0));
                        ASSERT_EQ(e, brute_lower_bound(s, c1));
                    }
                // Arbitrary codes, the end code, and each cell's own code and
                // its successor.
                std::uniform_int_distribution<std::uint64_t> code(0, end);
                for (int trial = 0; trial < 2000; ++trial) {
                    const std::uint64_t c = code(rng);
                    ASSERT_EQ(s.lower_bound(c), brute_lower_bound(s, c)) << c;
                }
                ASSERT_EQ(s.lower_bound(end), s.cells.size());
                for (const FineCell& c : s.cells) {
                    ASSERT_EQ(s.lower_bound(c.code), brute_lower_bound(s, c.code));
                    ASSERT_EQ(s.lower_bound(c.code + 1),
                              brute_lower_bound(s, c.code + 1));
                }
            }
}

TEST(FineSurfaceCodeIndex, WithoutTableLookupsEqualLowerBoundOverAllCells) {
    std::mt19937_64 rng(11);
    FineSurface s = random_surface(6, 500, false, rng);
    s.prefix_start.clear();
    std::uniform_int_distribution<std::uint64_t> code(0, std::uint64_t{1} << 18);
    for (int trial = 0; trial < 2000; ++trial) {
        const std::uint64_t c = code(rng);
        ASSERT_EQ(s.lower_bound(c), brute_lower_bound(s, c)) << c;
    }
}

TEST(FineSurfaceCodeIndex, TableStaysWithinEightBucketsPerCell) {
    std::mt19937_64 rng(3);
    for (std::size_t count : {1, 9, 64, 513, 4096}) {
        const FineSurface s = random_surface(10, count, false, rng);
        EXPECT_LE(s.prefix_start.size() - 1, 8 * count) << count;
    }
}

}  // namespace
}  // namespace isoray
