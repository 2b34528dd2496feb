// FineSurface's Morton bucket table answers every lookup exactly as a
// std::lower_bound over all of `cells` would; refine_octree gives the tree
// a build from scratch with the split leaves forced gives.

#include "engine/adaptive/build_octree.h"
#include "engine/adaptive/index_fine_surface.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <string_view>
#include <vector>

#include "engine/uniform/dual_contour.h"
#include "engine/volume/generate_volume.h"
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

// Every `stride`-th leaf of `tree` that holds surface, coarse or finest
// (a finest one stays a leaf).
std::vector<octree::CellKey> every_surface_leaf(const octree::Octree& tree,
                                                const FineSurface& s,
                                                std::size_t stride,
                                                std::size_t offset) {
    std::vector<octree::CellKey> out;
    std::size_t n = 0;
    for (const octree::CellKey& leaf : tree.leaves()) {
        const auto [b, e] = s.cells_in(leaf);
        if (b != e && n++ % stride == offset) out.push_back(leaf);
    }
    return out;
}

void expect_same_leaves(const octree::Octree& got, const octree::Octree& want) {
    ASSERT_EQ(got.leaf_count(), want.leaf_count());
    for (std::size_t i = 0; i < got.leaf_count(); ++i)
        ASSERT_EQ(got.leaves()[i], want.leaves()[i]) << i;
}

// Two rounds of refine_octree (as the adaptive mesher's fold rounds split
// leaves) against build_octree with every split leaf in force_split, on
// analytic and random fields, open and closed boundary, both policies: the
// same leaves, the same number of rule evaluations over the rounds, and
// `forced` counting the split leaves once each.
TEST(RefineOctree, EqualsABuildWithTheSplitLeavesForced) {
    // Random fields are complex nearly everywhere: their leaves are finest
    // (which stay leaves when split); the analytic ones have coarse ones.
    for (const char* spec : {"gen:torus:40", "gen:gyroid:64", "gen:tangle:36",
                             "gen:random:11:seed=4", "gen:random:12:seed=9"}) {
        const GeneratedVolume g = generate_volume(spec);
        for (bool closed : {false, true})
            for (ExecutionPolicy policy :
                 {ExecutionPolicy::Sequential, ExecutionPolicy::Parallel}) {
                SCOPED_TRACE(::testing::Message() << spec << " closed " << closed);
                DualContourParams dp;
                dp.isovalue = g.default_isovalue;
                dp.faces = FaceKind::Quads;
                dp.close_boundary = closed;
                dp.embedded = false;  // as adaptive_contour meshes
                const detail::FineMesh fine =
                    detail::dual_contour_with_cells(g.volume.view(), dp);
                const FineSurface s = index_fine_surface(
                    g.volume.view(), fine, dp.isovalue, closed);
                BuildOctreeParams bp;
                bp.isovalue = dp.isovalue;
                bp.tolerance = 1.0;
                bp.close_boundary = closed;
                bp.policy = policy;
                const auto view = g.volume.view();
                BuildOctreeResult first = build_octree(view, s, fine.mesh, bp);
                const std::size_t first_leaves = first.tree.leaf_count();
                const auto split1 = every_surface_leaf(first.tree, s, 4, 1);
                ASSERT_FALSE(split1.empty());
                const BuildOctreeStats first_stats = first.stats;
                BuildOctreeResult second = refine_octree(
                    view, s, fine.mesh, std::move(first), split1, bp);
                const auto split2 = every_surface_leaf(second.tree, s, 7, 3);
                BuildOctreeResult third = refine_octree(
                    view, s, fine.mesh, second, split2, bp);

                BuildOctreeParams forced = bp;
                forced.force_split = split1;
                const BuildOctreeResult want2 =
                    build_octree(view, s, fine.mesh, forced);
                expect_same_leaves(second.tree, want2.tree);
                forced.force_split.insert(forced.force_split.end(),
                                          split2.begin(), split2.end());
                const BuildOctreeResult want3 =
                    build_octree(view, s, fine.mesh, forced);
                expect_same_leaves(third.tree, want3.tree);
                EXPECT_EQ(second.stats.predicate_calls, want2.stats.predicate_calls);
                EXPECT_EQ(third.stats.predicate_calls, want3.stats.predicate_calls);
                EXPECT_EQ(third.stats.leaves_per_level, want3.stats.leaves_per_level);
                EXPECT_EQ(third.stats.coarse_surface_leaves,
                          want3.stats.coarse_surface_leaves);
                const auto coarse = [&](const std::vector<octree::CellKey>& v) {
                    return std::size_t(std::count_if(
                        v.begin(), v.end(), [&](const octree::CellKey& k) {
                            return k.level < s.box.depth;
                        }));
                };
                EXPECT_EQ(third.stats.forced, first_stats.forced +
                                                  coarse(split1) + coarse(split2));
                if (std::string_view(spec).starts_with("gen:random")) continue;
                EXPECT_GT(coarse(split1), 0u);
                EXPECT_GT(second.tree.leaf_count(), first_leaves);
            }
    }
}

}  // namespace
}  // namespace isoray
