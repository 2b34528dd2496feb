#include "octree/coarsen.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>

#include "octree/split_predicates.h"
#include "octree/subdivide.h"
#include "octree/validate.h"
#include "tests/octree/random_trees.h"

namespace isoray::octree {
namespace {

bool same_leaves(const Octree& a, const Octree& b) {
    return a.leaf_count() == b.leaf_count() &&
           std::equal(a.leaves().begin(), a.leaves().end(), b.leaves().begin());
}

TEST(Coarsen, AlwaysMergeCollapsesAnyBoxToTheRoot) {
    for (const IndexXyz& dims :
         {IndexXyz{16, 16, 16}, IndexXyz{37, 20, 9}, IndexXyz{1, 5, 2}}) {
        const Octree fine =
            subdivide({.dims_finest = dims}, MaxLevel{kMaxDepth}).tree;
        const CoarsenResult r =
            coarsen(fine, [](const CellKey&) { return true; });
        ASSERT_EQ(r.tree.leaf_count(), 1u);
        EXPECT_EQ(r.tree.leaf({0}), CellKey{});
        EXPECT_EQ(r.stats.leaves_before, fine.leaf_count());
        EXPECT_EQ(r.stats.leaves_after, 1u);
        EXPECT_TRUE(check_invariants(r.tree).is_valid);
    }
}

TEST(Coarsen, NeverMergeKeepsTheTree) {
    const Octree tree = testing::random_tree({21, 17, 30}, 4, 35, 2);
    const CoarsenResult r = coarsen(tree, [](const CellKey&) { return false; });
    EXPECT_TRUE(same_leaves(r.tree, tree));
    EXPECT_EQ(r.stats.merges, 0u);
}

// Merging every parent except those holding one finest cell, from the full
// tree, gives exactly the tree that refines towards that cell.
TEST(Coarsen, MergingAwayFromAPointEqualsRefiningTowardsIt) {
    const IndexXyz dims{37, 20, 9};
    const RootBox box = make_root_box(dims);
    const ContainsFinestCell near{{20, 7, 3}, box.depth};
    const Octree full =
        subdivide({.dims_finest = dims}, MaxLevel{kMaxDepth}).tree;
    const CoarsenResult merged =
        coarsen(full, [&](const CellKey& parent) { return !near(parent); });
    const Octree refined = subdivide({.dims_finest = dims}, near).tree;
    EXPECT_TRUE(same_leaves(merged.tree, refined));
    EXPECT_TRUE(check_invariants(merged.tree).is_valid);
}

TEST(Coarsen, MinLevelStopsMerging) {
    const Octree full =
        subdivide({.dims_finest = {16, 16, 16}}, MaxLevel{4}).tree;
    const CoarsenResult r =
        coarsen(full, [](const CellKey&) { return true; }, {.min_level = 2});
    EXPECT_EQ(r.tree.leaf_count(), 64u);
}

TEST(Coarsen, SequentialAndParallelAreIdentical) {
    for (std::uint64_t seed : {1u, 2u}) {
        const Octree tree = testing::random_tree({61, 40, 23}, seed, 50, 3);
        const testing::RandomSplit pred{seed + 100, 0, 60};
        const CoarsenResult seq =
            coarsen(tree, pred, {.policy = ExecutionPolicy::Sequential});
        const CoarsenResult par =
            coarsen(tree, pred, {.policy = ExecutionPolicy::Parallel});
        EXPECT_TRUE(same_leaves(seq.tree, par.tree));
        EXPECT_LT(seq.tree.leaf_count(), tree.leaf_count());
        EXPECT_EQ(seq.stats.merges, par.stats.merges);
        EXPECT_EQ(seq.stats.predicate_calls, par.stats.predicate_calls);
        EXPECT_TRUE(check_invariants(par.tree).is_valid);
    }
}

}  // namespace
}  // namespace isoray::octree
