#include "octree/neighbours.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "octree/split_predicates.h"
#include "octree/subdivide.h"
#include "tests/octree/random_trees.h"

namespace isoray::octree {
namespace {

bool overlap(const IndexBox& a, const IndexBox& b, int axis) {
    return a.min[axis] < b.max[axis] && b.min[axis] < a.max[axis];
}

// Does b touch a's side `side` (0 low, 1 high) along `axis`?
bool touches(const IndexBox& a, const IndexBox& b, int axis, int side) {
    return side ? a.max[axis] == b.min[axis] : a.min[axis] == b.max[axis];
}

std::vector<Neighbour> brute_face(const Octree& tree, LeafId id, int face) {
    const int d = tree.depth();
    const int a = face / 2, u = (a + 1) % 3, v = (a + 2) % 3;
    const IndexBox ba = box_finest(tree.leaf(id), d);
    std::vector<Neighbour> out;
    for (std::uint32_t j = 0; j < tree.leaf_count(); ++j) {
        const IndexBox bb = box_finest(tree.leaf({j}), d);
        if (touches(ba, bb, a, face & 1) && overlap(ba, bb, u) &&
            overlap(ba, bb, v))
            out.push_back(
                {LeafId{j}, tree.leaf({j}).level - tree.leaf(id).level});
    }
    return out;
}

std::vector<Neighbour> brute_edge(const Octree& tree, LeafId id, int edge) {
    const int d = tree.depth();
    const int a = edge / 4, u = (a + 1) % 3, v = (a + 2) % 3;
    const IndexBox ba = box_finest(tree.leaf(id), d);
    std::vector<Neighbour> out;
    for (std::uint32_t j = 0; j < tree.leaf_count(); ++j) {
        const IndexBox bb = box_finest(tree.leaf({j}), d);
        if (touches(ba, bb, u, edge & 1) &&
            touches(ba, bb, v, (edge >> 1) & 1) && overlap(ba, bb, a))
            out.push_back(
                {LeafId{j}, tree.leaf({j}).level - tree.leaf(id).level});
    }
    return out;
}

TEST(Neighbours, FaceAndEdgeNeighboursMatchBruteForceOnRandomTrees) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        const Octree tree = testing::random_tree({21, 17, 30}, seed, 35, 2);
        for (std::uint32_t i = 0; i < tree.leaf_count(); ++i) {
            for (int f = 0; f < 6; ++f)
                ASSERT_EQ(face_neighbours(tree, {i}, f),
                          brute_face(tree, {i}, f))
                    << "leaf " << i << " face " << f;
            for (int e = 0; e < 12; ++e)
                ASSERT_EQ(edge_neighbours(tree, {i}, e),
                          brute_edge(tree, {i}, e))
                    << "leaf " << i << " edge " << e;
        }
    }
}

// Point refinement: the level-1 leaf next to the refined octant sees, across
// one face, finer leaves of three different levels.
TEST(Neighbours, CoarseLeafSeesFinerLeavesOfSeveralLevelsAcrossOneFace) {
    const Octree tree = subdivide({.dims_finest = {16, 16, 16}},
                                  ContainsFinestCell{{8, 0, 0}, 4})
                            .tree;
    const auto id = tree.find_leaf({0, 0, 0});
    ASSERT_TRUE(id);
    ASSERT_EQ(tree.leaf(*id).level, 1);
    const std::vector<Neighbour> n = face_neighbours(tree, *id, 1);
    std::vector<int> deltas;
    for (const Neighbour& x : n) deltas.push_back(x.level_delta);
    // 3 level-2 + 3 level-3 + 4 level-4 leaves tile the 8×8 face.
    EXPECT_EQ(deltas, (std::vector<int>{3, 3, 3, 3, 2, 2, 2, 1, 1, 1}));
    // Seen from a finest leaf the same face has one coarser neighbour.
    const auto fine = tree.find_leaf({8, 0, 0});
    ASSERT_TRUE(fine);
    EXPECT_EQ(face_neighbours(tree, *fine, 0),
              (std::vector<Neighbour>{{*id, -3}}));
}

TEST(Neighbours, BoundaryFacesHaveNoNeighbours) {
    const Octree tree = testing::random_tree({5, 9, 3}, 4);
    for (std::uint32_t i = 0; i < tree.leaf_count(); ++i) {
        const IndexBox b = box_finest(tree.leaf({i}), tree.depth());
        for (int a = 0; a < 3; ++a) {
            if (b.min[a] == 0) {
                EXPECT_TRUE(face_neighbours(tree, {i}, 2 * a).empty());
            }
            if (b.max[a] >= tree.box().dims_finest[a]) {
                EXPECT_TRUE(face_neighbours(tree, {i}, 2 * a + 1).empty());
            }
        }
    }
}

}  // namespace
}  // namespace isoray::octree
