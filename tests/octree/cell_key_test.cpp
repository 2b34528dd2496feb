#include "octree/cell_key.h"

#include <gtest/gtest.h>

#include <cstdint>

namespace isoray::octree {
namespace {

TEST(CellKey, ChildThenParentIsIdentityAndChildIndexRoundTrips) {
    const CellKey key{3, {5, 2, 7}};
    for (int k = 0; k < 8; ++k) {
        const CellKey c = key.child(k);
        EXPECT_EQ(c.level, 4);
        EXPECT_EQ(c.parent(), key);
        EXPECT_EQ(c.child_index(), k);
        EXPECT_TRUE(contains(key, c));
        EXPECT_FALSE(contains(c, key));
    }
}

TEST(CellKey, ChildMortonIsParentTimesEightPlusChildIndex) {
    const CellKey key{4, {9, 14, 3}};
    for (int k = 0; k < 8; ++k)
        EXPECT_EQ(key.child(k).morton(), key.morton() * 8 + std::uint64_t(k));
}

TEST(CellKey, AncestorAndContainsAgreeWithFinestBoxes) {
    const int depth = 5;
    const CellKey fine{5, {19, 6, 30}};
    for (int l = 0; l <= depth; ++l) {
        const CellKey a = fine.ancestor(l);
        EXPECT_TRUE(contains(a, fine));
        const IndexXyz lo = min_corner_finest(a, depth);
        const std::uint32_t s = size_finest(a, depth);
        for (int axis = 0; axis < 3; ++axis) {
            EXPECT_LE(lo[axis], fine.ijk[axis]);
            EXPECT_LT(fine.ijk[axis], lo[axis] + s);
        }
    }
    EXPECT_FALSE(contains(CellKey{1, {1, 0, 0}}, fine));
    EXPECT_TRUE(contains(fine, fine));
}

TEST(CellKey, FinestCodesOfChildrenPartitionTheParentRange) {
    const int depth = 6;
    const CellKey key{2, {3, 1, 2}};
    const std::uint64_t lo = finest_code(key, depth);
    EXPECT_EQ(finest_cell_count(key, depth), std::uint64_t{1} << 12);
    std::uint64_t expect = lo;
    for (int k = 0; k < 8; ++k) {
        const CellKey c = key.child(k);
        EXPECT_EQ(finest_code(c, depth), expect);
        expect += finest_cell_count(c, depth);
    }
    EXPECT_EQ(expect, lo + finest_cell_count(key, depth));
}

TEST(CellKey, CornersSpanOneCellSize) {
    const int depth = 4;
    const CellKey key{2, {1, 3, 0}};
    const std::uint32_t s = size_finest(key, depth);
    EXPECT_EQ(s, 4u);
    EXPECT_EQ(corner_finest(key, depth, 0), (IndexXyz{4, 12, 0}));
    EXPECT_EQ(corner_finest(key, depth, 7), (IndexXyz{8, 16, 4}));
    EXPECT_EQ(corner_finest(key, depth, 2), (IndexXyz{4, 16, 0}));
}

}  // namespace
}  // namespace isoray::octree
