#include "octree/octree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "octree/split_predicates.h"
#include "tests/octree/random_trees.h"

namespace isoray::octree {
namespace {

TEST(Octree, RootBoxDepthIsCeilLog2OfLargestDim) {
    EXPECT_EQ(make_root_box({1, 1, 1}).depth, 0);
    EXPECT_EQ(make_root_box({2, 1, 1}).depth, 1);
    EXPECT_EQ(make_root_box({37, 20, 9}).depth, 6);
    EXPECT_EQ(make_root_box({64, 64, 64}).depth, 6);
    EXPECT_EQ(make_root_box({3, 65, 2}).depth, 7);
    EXPECT_THROW(make_root_box({0, 1, 1}), std::invalid_argument);
}

// Brute force: paint every finest cell with the leaf whose box holds it.
TEST(Octree, FindLeafAgreesWithBruteForceOnRandomTrees) {
    for (std::uint64_t seed : {11u, 12u, 13u}) {
        const IndexXyz dims{13, 22, 7};
        const Octree tree = testing::random_tree(dims, seed);
        const int d = tree.depth();
        std::vector<std::int64_t> owner(
            std::size_t{dims[0]} * dims[1] * dims[2], -1);
        for (std::uint32_t i = 0; i < tree.leaf_count(); ++i) {
            const IndexBox b = clip_to_data(tree.leaf({i}), tree.box());
            for (std::uint32_t z = b.min[2]; z < b.max[2]; ++z)
                for (std::uint32_t y = b.min[1]; y < b.max[1]; ++y)
                    for (std::uint32_t x = b.min[0]; x < b.max[0]; ++x)
                        owner[(std::size_t{z} * dims[1] + y) * dims[0] + x] = i;
        }
        for (std::uint32_t z = 0; z < dims[2]; ++z)
            for (std::uint32_t y = 0; y < dims[1]; ++y)
                for (std::uint32_t x = 0; x < dims[0]; ++x) {
                    const auto id = tree.find_leaf({x, y, z});
                    ASSERT_TRUE(id.has_value());
                    ASSERT_EQ(
                        std::int64_t{id->index},
                        owner[(std::size_t{z} * dims[1] + y) * dims[0] + x]);
                }
        EXPECT_FALSE(tree.find_leaf({dims[0], 0, 0}).has_value());
        EXPECT_FALSE(tree.find_leaf({0, 0, (1u << d) - 1}).has_value());
    }
}

// leaves_in(key) is the set of leaves overlapping key.
TEST(Octree, LeavesInAgreesWithBruteForceOverlap) {
    const Octree tree = testing::random_tree({19, 30, 11}, 5);
    const int d = tree.depth();
    std::mt19937 rng(3);
    auto pick = [&](std::uint32_t n) {
        return static_cast<std::uint32_t>(rng() % n);
    };
    for (int trial = 0; trial < 400; ++trial) {
        const int level = static_cast<int>(rng() % (d + 1));
        const std::uint32_t n = 1u << level;
        const CellKey key{static_cast<std::uint8_t>(level),
                          {pick(n), pick(n), pick(n)}};
        std::vector<std::uint32_t> want;
        const IndexBox kb = box_finest(key, d);
        for (std::uint32_t i = 0; i < tree.leaf_count(); ++i) {
            const IndexBox lb = box_finest(tree.leaf({i}), d);
            bool overlap = true;
            for (int a = 0; a < 3; ++a)
                overlap =
                    overlap && lb.min[a] < kb.max[a] && kb.min[a] < lb.max[a];
            if (overlap) want.push_back(i);
        }
        const LeafRange got = tree.leaves_in(key);
        ASSERT_EQ(got.size(), want.size()) << trial;
        for (std::uint32_t j = 0; j < got.size(); ++j)
            ASSERT_EQ(got.begin + j, want[j]);
    }
}

TEST(Octree, FromLeavesSortsAValidShuffledLeafSet) {
    const Octree tree = testing::random_tree({9, 9, 9}, 21);
    std::vector<CellKey> shuffled(tree.leaves().begin(), tree.leaves().end());
    std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(1));
    const Octree rebuilt = Octree::from_leaves(tree.box(), shuffled);
    ASSERT_EQ(rebuilt.leaf_count(), tree.leaf_count());
    EXPECT_TRUE(std::equal(rebuilt.leaves().begin(), rebuilt.leaves().end(),
                           tree.leaves().begin()));
}

TEST(Octree, FromLeavesRejectsOverlapGapAndPadding) {
    const RootBox box = make_root_box({3, 4, 4});  // depth 2, root 4³
    std::vector<CellKey> level1;
    for (int k = 0; k < 8; ++k) level1.push_back(CellKey{}.child(k));
    EXPECT_NO_THROW(Octree::from_leaves(box, level1));
    // gap: drop one octant
    std::vector<CellKey> gap(level1.begin(), level1.end() - 1);
    EXPECT_THROW(Octree::from_leaves(box, gap), std::invalid_argument);
    // overlap: add a child of an existing leaf
    std::vector<CellKey> overlap = level1;
    overlap.push_back(level1[0].child(0));
    EXPECT_THROW(Octree::from_leaves(box, overlap), std::invalid_argument);
    // padding: with n_x = 1 the high-x level-1 octants are outside the data
    const RootBox thin = make_root_box({1, 4, 4});
    EXPECT_THROW(Octree::from_leaves(thin, level1), std::invalid_argument);
}

}  // namespace
}  // namespace isoray::octree
