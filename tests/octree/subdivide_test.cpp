#include "octree/subdivide.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <span>
#include <vector>

#include "octree/split_predicates.h"
#include "octree/validate.h"
#include "tests/octree/random_trees.h"

namespace isoray::octree {
namespace {

std::uint64_t volume(const IndexXyz& d) {
    return std::uint64_t{d[0]} * d[1] * d[2];
}

// Uniform refinement of a 16³ cube to level L gives 8^L equal leaves, and
// the breadth-first pass creates Σ_{l ≤ L} 8^l cells.
TEST(Subdivide, UniformSplitOfCubeToLevelLGivesEightToTheLLeaves) {
    for (int L = 0; L <= 4; ++L) {
        SCOPED_TRACE(L);
        const SubdivideResult r =
            subdivide({.dims_finest = {16, 16, 16}}, MaxLevel{L});
        const std::size_t want = std::size_t{1} << (3 * L);
        EXPECT_EQ(r.tree.leaf_count(), want);
        EXPECT_EQ(r.stats.leaf_count, want);
        EXPECT_EQ(r.stats.leaves_per_level[static_cast<std::size_t>(L)], want);
        std::size_t cells = 0;
        for (int l = 0; l <= L; ++l) cells += std::size_t{1} << (3 * l);
        EXPECT_EQ(r.stats.cells_visited, cells);
        EXPECT_EQ(r.stats.cells_split, cells - want);
        for (const CellKey& k : r.tree.leaves()) EXPECT_EQ(k.level, L);
        EXPECT_TRUE(check_invariants(r.tree).is_valid)
            << check_invariants(r.tree).first_violation;
    }
}

TEST(Subdivide, MaxLevelParamCapsRefinement) {
    const SubdivideResult r =
        subdivide({.dims_finest = {16, 16, 16}, .max_level = 2}, MaxLevel{10});
    EXPECT_EQ(r.tree.leaf_count(), 64u);
    EXPECT_EQ(r.stats.predicate_calls, 1u + 8u);
}

// 37×20×9 refined to the finest level: one leaf per data cell, and padding
// (the rest of the 64³ root) never appears.
TEST(Subdivide, NonPowerOfTwoBoxRefinedFullyHasOneLeafPerDataCell) {
    const IndexXyz dims{37, 20, 9};
    const SubdivideResult r = subdivide({.dims_finest = dims}, MaxLevel{64});
    EXPECT_EQ(r.tree.depth(), 6);
    EXPECT_EQ(r.tree.leaf_count(), volume(dims));
    EXPECT_TRUE(check_invariants(r.tree).is_valid);
}

TEST(Subdivide, NonPowerOfTwoBoxIsTiledExactlyByAdaptiveLeaves) {
    for (const IndexXyz& dims : {IndexXyz{37, 20, 9}, IndexXyz{5, 33, 17},
                                 IndexXyz{1, 1, 1}, IndexXyz{3, 1, 2}}) {
        for (std::uint64_t seed : {1u, 2u, 3u}) {
            const Octree tree = testing::random_tree(dims, seed);
            const InvariantReport report = check_invariants(tree);
            EXPECT_TRUE(report.is_valid) << report.first_violation;
            std::uint64_t clipped = 0;
            for (const CellKey& k : tree.leaves()) {
                EXPECT_TRUE(intersects_data(k, tree.box()));
                clipped += clip_to_data(k, tree.box()).volume();
            }
            EXPECT_EQ(clipped, volume(dims));
        }
    }
}

TEST(Subdivide, CrossesDataBoundaryKeepsEveryLeafInsideTheData) {
    const IndexXyz dims{37, 20, 9};
    const RootBox box = make_root_box(dims);
    const SubdivideResult r =
        subdivide({.dims_finest = dims}, CrossesDataBoundary{box});
    std::uint64_t sum = 0;
    for (const CellKey& k : r.tree.leaves()) {
        EXPECT_TRUE(inside_data(k, box));
        sum += box_finest(k, box.depth).volume();
    }
    EXPECT_EQ(sum, volume(dims));
}

// Refining towards one finest cell leaves a level-1 leaf whose face meets
// leaves of every level 2 … depth: face neighbours differ by ≥ 3 levels.
TEST(Subdivide, PointRefinementMakesFaceNeighboursThreeOrMoreLevelsApart) {
    const IndexXyz dims{32, 32, 32};
    const RootBox box = make_root_box(dims);
    const SubdivideResult r = subdivide(
        {.dims_finest = dims}, ContainsFinestCell{{16, 3, 5}, box.depth});
    EXPECT_EQ(r.stats.leaves_per_level[0], 0u);
    for (int l = 1; l <= box.depth; ++l)
        EXPECT_EQ(r.stats.leaves_per_level[static_cast<std::size_t>(l)],
                  l == box.depth ? 8u : 7u);
    int largest_jump = 0;
    const auto leaves = r.tree.leaves();
    for (const CellKey& a : leaves)
        for (const CellKey& b : leaves) {
            const IndexBox ba = box_finest(a, box.depth);
            const IndexBox bb = box_finest(b, box.depth);
            for (int axis = 0; axis < 3; ++axis) {
                const int u = (axis + 1) % 3, v = (axis + 2) % 3;
                const bool touch =
                    ba.max[axis] == bb.min[axis] && ba.min[u] < bb.max[u] &&
                    bb.min[u] < ba.max[u] && ba.min[v] < bb.max[v] &&
                    bb.min[v] < ba.max[v];
                if (touch)
                    largest_jump = std::max(largest_jump, b.level - a.level);
            }
        }
    EXPECT_GE(largest_jump, 3);
}

TEST(Subdivide, SequentialAndParallelBuildsAreIdentical) {
    for (std::uint64_t seed : {7u, 8u, 9u}) {
        const IndexXyz dims{61, 40, 23};
        const testing::RandomSplit pred{seed, 2, 45};
        const SubdivideResult seq = subdivide(
            {.dims_finest = dims, .policy = ExecutionPolicy::Sequential}, pred);
        const SubdivideResult par = subdivide(
            {.dims_finest = dims, .policy = ExecutionPolicy::Parallel}, pred);
        ASSERT_EQ(seq.tree.leaf_count(), par.tree.leaf_count());
        for (std::size_t i = 0; i < seq.tree.leaf_count(); ++i)
            ASSERT_EQ(seq.tree.leaves()[i], par.tree.leaves()[i]) << i;
        EXPECT_EQ(seq.stats.cells_visited, par.stats.cells_visited);
        EXPECT_EQ(seq.stats.cells_split, par.stats.cells_split);
        EXPECT_EQ(seq.stats.leaves_per_level, par.stats.leaves_per_level);
    }
}

// refine(tree of P, S, P) is subdivide with "P, or the cell contains a key
// of S" (the oracle), leaf for leaf, whatever leaves S holds (every third
// or every 17th leaf of random trees over odd boxes), for both policies,
// with P asked only about cells the first tree does not have.
TEST(Refine, EqualsSubdivideWithTheSplitLeavesForced) {
    for (std::uint64_t seed : {11u, 12u, 13u, 14u}) {
        const IndexXyz dims{37 + std::uint32_t(seed), 20, 9 + 2 * std::uint32_t(seed)};
        const testing::RandomSplit pred{seed, 1, 40};
        const SubdivideResult first = subdivide({.dims_finest = dims}, pred);
        for (std::size_t stride : {3u, 17u}) {
            std::vector<CellKey> split;
            for (std::size_t i = seed % stride; i < first.tree.leaf_count();
                 i += stride)
                split.push_back(first.tree.leaves()[i]);
            if (!split.empty()) split.push_back(split.front());  // a repeat
            const auto forced = [&](const CellKey& key) {
                if (pred(key)) return true;
                for (const CellKey& k : split)
                    if (contains(key, k)) return true;
                return false;
            };
            const SubdivideResult want =
                subdivide({.dims_finest = dims}, forced);
            for (ExecutionPolicy policy :
                 {ExecutionPolicy::Sequential, ExecutionPolicy::Parallel}) {
                SCOPED_TRACE(::testing::Message() << seed << " " << stride);
                std::atomic<std::size_t> asked{0};
                const SubdivideResult got = refine(
                    first.tree, split, {.policy = policy},
                    [&](const CellKey& key) {
                        ++asked;
                        for (const CellKey& leaf : first.tree.leaves())
                            EXPECT_FALSE(contains(key, leaf))
                                << "asked about a cell of the first tree";
                        return pred(key);
                    });
                ASSERT_EQ(got.tree.leaf_count(), want.tree.leaf_count());
                for (std::size_t i = 0; i < got.tree.leaf_count(); ++i)
                    ASSERT_EQ(got.tree.leaves()[i], want.tree.leaves()[i]) << i;
                EXPECT_EQ(got.stats.predicate_calls, asked.load());
                EXPECT_EQ(got.stats.leaves_per_level, want.stats.leaves_per_level);
                EXPECT_EQ(first.stats.cells_split + got.stats.cells_split,
                          want.stats.cells_split);
                EXPECT_TRUE(check_invariants(got.tree).is_valid);
            }
        }
    }
}

TEST(Refine, SplittingNothingKeepsTheTreeAndANonLeafThrows) {
    const IndexXyz dims{19, 23, 8};
    const Octree tree = testing::random_tree(dims, 5);
    const SubdivideResult same = refine(tree, {}, {}, MaxLevel{64});
    ASSERT_EQ(same.tree.leaf_count(), tree.leaf_count());
    for (std::size_t i = 0; i < tree.leaf_count(); ++i)
        EXPECT_EQ(same.tree.leaves()[i], tree.leaves()[i]);
    EXPECT_EQ(same.stats.predicate_calls, 0u);
    const CellKey root{};
    EXPECT_THROW(refine(tree, std::span(&root, 1), {}, MaxLevel{64}),
                 std::invalid_argument);
    const CellKey below = tree.leaves()[0].child(0);
    EXPECT_THROW(refine(tree, std::span(&below, 1), {}, MaxLevel{64}),
                 std::invalid_argument);
}

TEST(Subdivide, ZeroDimensionThrows) {
    EXPECT_THROW(subdivide({.dims_finest = {4, 0, 4}}, MaxLevel{1}),
                 std::invalid_argument);
}

}  // namespace
}  // namespace isoray::octree
