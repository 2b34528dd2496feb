#include "octree/dual_traversal.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <ostream>
#include <set>
#include <tuple>
#include <vector>

#include "octree/split_predicates.h"
#include "octree/subdivide.h"
#include "tests/octree/random_trees.h"

namespace isoray::octree {
namespace {

// ---------------------------------------------------------------------------
// Independent brute force over the padded tree, at finest resolution.
//
// Every finest unit cube (inside the root or in the ring of root-sized
// neighbours) belongs to exactly one cell of the padded tree: a leaf, an
// empty padding cell (the first cell on its root path that misses the data
// box), or an empty root neighbour. A unit edge is part of a minimal edge iff
// its four unit cubes belong to ≥ 3 distinct cells (2 means inside a face, 1
// inside a cell); the minimal edge is the run of unit edges with the same
// four cells. Likewise a unit face is part of a minimal face iff its two
// cubes belong to different cells.

// (is_leaf, level, a, b, c): a leaf is (1, 0, id, 0, 0), an empty cell
// (0, level, ijk) or, for root neighbours, (0, −1, offset in root units).
using CellId = std::tuple<int, int, std::int64_t, std::int64_t, std::int64_t>;

class PaddedTree {
   public:
    explicit PaddedTree(const Octree& tree) : tree_(tree) {
        for (std::uint32_t i = 0; i < tree.leaf_count(); ++i)
            index_[tree.leaf({i})] = i;
    }

    std::int64_t root() const { return std::int64_t{1} << tree_.depth(); }

    CellId owner(std::array<std::int64_t, 3> p) const {
        const std::int64_t r = root();
        bool outside = false;
        std::array<std::int64_t, 3> off{};
        for (int a = 0; a < 3; ++a) {
            off[a] = p[a] < 0 ? -1 : (p[a] >= r ? 1 : 0);
            outside = outside || off[a] != 0;
        }
        if (outside) return {0, -1, off[0], off[1], off[2]};
        const CellKey fine = finest_cell(
            {static_cast<std::uint32_t>(p[0]), static_cast<std::uint32_t>(p[1]),
             static_cast<std::uint32_t>(p[2])},
            tree_.depth());
        for (int l = 0; l <= tree_.depth(); ++l) {
            const CellKey k = fine.ancestor(l);
            const auto it = index_.find(k);
            if (it != index_.end()) return {1, 0, it->second, 0, 0};
            if (!intersects_data(k, tree_.box()))
                return {0, l, k.ijk[0], k.ijk[1], k.ijk[2]};
        }
        ADD_FAILURE() << "finest cube in the data box without a leaf";
        return {};
    }

    static std::optional<LeafId> leaf_of(const CellId& c) {
        if (std::get<0>(c) == 0) return std::nullopt;
        return LeafId{static_cast<std::uint32_t>(std::get<2>(c))};
    }

   private:
    struct KeyLess {
        bool operator()(const CellKey& a, const CellKey& b) const {
            return std::tie(a.level, a.ijk) < std::tie(b.level, b.ijk);
        }
    };
    const Octree& tree_;
    std::map<CellKey, std::uint32_t, KeyLess> index_;
};

// Comparable summary of a minimal edge.
using EdgeSig = std::tuple<int, IndexXyz, std::uint32_t,
                           std::array<std::optional<LeafId>, 4>>;

std::vector<EdgeSig> brute_force_edges(const Octree& tree) {
    const PaddedTree padded(tree);
    const std::int64_t r = padded.root();
    struct Run {
        int axis;
        IndexXyz begin;
        std::uint32_t length;
        std::int64_t last_t;
    };
    std::map<std::tuple<int, std::array<CellId, 4>>, Run> runs;
    for (int a = 0; a < 3; ++a) {
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        for (std::int64_t lu = 0; lu <= r; ++lu)
            for (std::int64_t lv = 0; lv <= r; ++lv)
                for (std::int64_t t = 0; t < r; ++t) {
                    std::array<CellId, 4> cells;
                    bool any_leaf = false;
                    for (int s = 0; s < 4; ++s) {
                        std::array<std::int64_t, 3> p{};
                        p[a] = t;
                        p[u] = lu - 1 + kSlotQuadrant[s][0];
                        p[v] = lv - 1 + kSlotQuadrant[s][1];
                        cells[s] = padded.owner(p);
                        any_leaf = any_leaf || std::get<0>(cells[s]) == 1;
                    }
                    const std::set<CellId> distinct(cells.begin(), cells.end());
                    if (!any_leaf || distinct.size() < 3) continue;
                    const auto key = std::make_tuple(a, cells);
                    auto it = runs.find(key);
                    if (it == runs.end()) {
                        IndexXyz b{};
                        b[a] = static_cast<std::uint32_t>(t);
                        b[u] = static_cast<std::uint32_t>(lu);
                        b[v] = static_cast<std::uint32_t>(lv);
                        runs.emplace(key, Run{a, b, 1, t});
                    } else {
                        // The same four cells must form one contiguous run.
                        EXPECT_EQ(it->second.last_t + 1, t);
                        it->second.last_t = t;
                        ++it->second.length;
                    }
                }
    }
    std::vector<EdgeSig> out;
    for (const auto& [key, run] : runs) {
        std::array<std::optional<LeafId>, 4> leaves;
        for (int s = 0; s < 4; ++s)
            leaves[s] = PaddedTree::leaf_of(std::get<1>(key)[s]);
        out.emplace_back(run.axis, run.begin, run.length, leaves);
    }
    std::sort(out.begin(), out.end());
    return out;
}

using FaceSig = std::tuple<int, IndexXyz, std::uint32_t,
                           std::array<std::optional<LeafId>, 2>>;

std::vector<FaceSig> brute_force_faces(const Octree& tree) {
    const PaddedTree padded(tree);
    const std::int64_t r = padded.root();
    struct Patch {
        IndexXyz min;
        IndexXyz max;
        std::uint64_t area;
    };
    std::map<std::tuple<int, CellId, CellId>, Patch> patches;
    for (int a = 0; a < 3; ++a) {
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        for (std::int64_t w = 0; w <= r; ++w)
            for (std::int64_t pu = 0; pu < r; ++pu)
                for (std::int64_t pv = 0; pv < r; ++pv) {
                    std::array<std::int64_t, 3> p{};
                    p[a] = w - 1;
                    p[u] = pu;
                    p[v] = pv;
                    const CellId lo = padded.owner(p);
                    p[a] = w;
                    const CellId hi = padded.owner(p);
                    if (lo == hi ||
                        (std::get<0>(lo) == 0 && std::get<0>(hi) == 0))
                        continue;
                    IndexXyz q{};
                    q[a] = static_cast<std::uint32_t>(w);
                    q[u] = static_cast<std::uint32_t>(pu);
                    q[v] = static_cast<std::uint32_t>(pv);
                    auto [it, fresh] = patches.try_emplace(
                        std::make_tuple(a, lo, hi), Patch{q, q, 0});
                    for (int b = 0; b < 3; ++b) {
                        it->second.min[b] = std::min(it->second.min[b], q[b]);
                        it->second.max[b] = std::max(it->second.max[b], q[b]);
                    }
                    ++it->second.area;
                }
    }
    std::vector<FaceSig> out;
    for (const auto& [key, patch] : patches) {
        const int a = std::get<0>(key);
        const std::uint32_t side =
            patch.max[(a + 1) % 3] - patch.min[(a + 1) % 3] + 1;
        // Each minimal face is a full square of unit faces.
        EXPECT_EQ(patch.area, std::uint64_t{side} * side);
        out.emplace_back(a, patch.min, side,
                         std::array<std::optional<LeafId>, 2>{
                             PaddedTree::leaf_of(std::get<1>(key)),
                             PaddedTree::leaf_of(std::get<2>(key))});
    }
    std::sort(out.begin(), out.end());
    return out;
}

std::vector<EdgeSig> traversal_edges(const Octree& tree) {
    std::vector<EdgeSig> out;
    for_each_minimal_edge(tree, [&](const MinimalEdge& e) {
        out.emplace_back(e.axis, e.begin_finest, e.length_finest, e.leaves);
    });
    std::sort(out.begin(), out.end());
    return out;
}

std::vector<FaceSig> traversal_faces(const Octree& tree) {
    std::vector<FaceSig> out;
    for_each_minimal_face(tree, [&](const MinimalFace& f) {
        out.emplace_back(f.axis, f.min_finest, f.size_finest, f.leaves);
    });
    std::sort(out.begin(), out.end());
    return out;
}

// ---------------------------------------------------------------------------

struct RandomCase {
    IndexXyz dims;
    std::uint64_t seed;
};

void PrintTo(const RandomCase& c, std::ostream* os) {
    *os << c.dims[0] << "x" << c.dims[1] << "x" << c.dims[2] << " seed "
        << c.seed;
}

class DualTraversalRandom : public ::testing::TestWithParam<RandomCase> {};

TEST_P(DualTraversalRandom, EveryMinimalEdgeVisitedOnceWithTheLeavesAroundIt) {
    const Octree tree =
        testing::random_tree(GetParam().dims, GetParam().seed, 35, 2);
    const std::vector<EdgeSig> got = traversal_edges(tree);
    EXPECT_EQ(std::adjacent_find(got.begin(), got.end()), got.end())
        << "an edge was visited twice";
    const std::vector<EdgeSig> want = brute_force_edges(tree);
    EXPECT_EQ(got.size(), want.size());
    EXPECT_TRUE(got == want);
}

TEST_P(DualTraversalRandom, EveryMinimalFaceVisitedOnceWithItsTwoLeaves) {
    const Octree tree =
        testing::random_tree(GetParam().dims, GetParam().seed, 35, 2);
    const std::vector<FaceSig> got = traversal_faces(tree);
    EXPECT_EQ(std::adjacent_find(got.begin(), got.end()), got.end());
    const std::vector<FaceSig> want = brute_force_faces(tree);
    EXPECT_EQ(got.size(), want.size());
    EXPECT_TRUE(got == want);
}

INSTANTIATE_TEST_SUITE_P(
    NonPowerOfTwoBoxes, DualTraversalRandom,
    ::testing::Values(RandomCase{{13, 7, 10}, 1}, RandomCase{{13, 7, 10}, 2},
                      RandomCase{{16, 16, 16}, 3}, RandomCase{{5, 9, 3}, 4},
                      RandomCase{{21, 17, 30}, 5}, RandomCase{{1, 1, 1}, 6},
                      RandomCase{{2, 1, 3}, 7}, RandomCase{{37, 20, 9}, 8}));

TEST(DualTraversal, RandomTreesUnderTestMixManyLevels) {
    const Octree tree = testing::random_tree({21, 17, 30}, 5);
    const std::vector<std::size_t> per_level = tree.leaves_per_level();
    int levels_present = 0;
    for (std::size_t c : per_level) levels_present += c > 0;
    EXPECT_GE(levels_present, 4);
}

// Uniform finest refinement of n³ (n not a power of two): the minimal edges
// are the grid edges, 3·n·(n+1)², of which 3·n·(n−1)² are interior (4 leaves).
TEST(DualTraversal, UniformGridVisitsExactlyTheGridEdges) {
    for (std::uint32_t n : {1u, 5u, 6u, 11u}) {
        SCOPED_TRACE(n);
        const Octree tree =
            subdivide({.dims_finest = {n, n, n}}, MaxLevel{kMaxDepth}).tree;
        std::size_t all = 0, interior = 0;
        for_each_minimal_edge(tree, [&](const MinimalEdge& e) {
            ++all;
            interior += !e.is_boundary();
            EXPECT_EQ(e.length_finest, 1u);
        });
        EXPECT_EQ(all, 3 * n * (n + 1) * (n + 1));
        EXPECT_EQ(interior, 3 * n * (n - 1) * (n - 1));
    }
}

// A level-1 leaf [0,8)³ of a 16³ root faces, across x = 8, leaves of levels
// 2, 3 and 4 (refinement towards the finest cell (8,0,0)). Every unit
// segment of every leaf edge in that face is covered by exactly one visited
// minimal edge, and visited edges cover nothing else: no cracks.
TEST(DualTraversal, LeavesFourLevelsApartAlongOneFaceLeaveNoCracks) {
    const Octree tree = subdivide({.dims_finest = {16, 16, 16}},
                                  ContainsFinestCell{{8, 0, 0}, 4})
                            .tree;
    const int d = tree.depth();
    constexpr std::uint32_t kPlane = 8;
    const auto in_face = [](const IndexBox& b) {
        return b.min[1] < 8 && b.min[2] < 8 && b.max[1] <= 8 && b.max[2] <= 8;
    };
    // unit segment: (axis, x, y, z of its low end)
    using Seg = std::tuple<int, std::uint32_t, std::uint32_t, std::uint32_t>;
    std::set<Seg> leaf_segments;
    std::set<int> left_levels, right_levels;
    for (const CellKey& k : tree.leaves()) {
        const IndexBox b = box_finest(k, d);
        if (!in_face(b)) continue;
        if (b.max[0] == kPlane) left_levels.insert(k.level);
        if (b.min[0] == kPlane) right_levels.insert(k.level);
        if (b.max[0] != kPlane && b.min[0] != kPlane) continue;
        for (int axis : {1, 2}) {
            const int other = axis == 1 ? 2 : 1;
            for (std::uint32_t o : {b.min[other], b.max[other]})
                for (std::uint32_t t = b.min[axis]; t < b.max[axis]; ++t) {
                    IndexXyz p{kPlane, 0, 0};
                    p[axis] = t;
                    p[other] = o;
                    leaf_segments.emplace(axis, p[0], p[1], p[2]);
                }
        }
    }
    EXPECT_EQ(left_levels, (std::set<int>{1}));
    EXPECT_EQ(right_levels, (std::set<int>{2, 3, 4}));

    std::map<Seg, int> visited;
    for_each_minimal_edge(tree, [&](const MinimalEdge& e) {
        if (e.axis == 0 || e.begin_finest[0] != kPlane) return;
        const IndexXyz end = e.end_finest();
        if (end[1] > 8 || end[2] > 8) return;
        for (std::uint32_t t = 0; t < e.length_finest; ++t) {
            IndexXyz p = e.begin_finest;
            p[static_cast<std::size_t>(e.axis)] += t;
            ++visited[Seg{e.axis, p[0], p[1], p[2]}];
        }
    });
    for (const Seg& s : leaf_segments) {
        const auto it = visited.find(s);
        ASSERT_NE(it, visited.end()) << "crack at a leaf edge segment";
        EXPECT_EQ(it->second, 1);
    }
    for (const auto& [s, count] : visited)
        EXPECT_TRUE(leaf_segments.count(s)) << "visited edge on no leaf edge";
}

// Interior edges whose leaves are four distinct cells lie on an edge of each
// (slot_edge_index); when a leaf fills two slots, the edge is in its face.
TEST(DualTraversal, MinimalEdgeLiesOnTheSlotEdgeOfEveryLeafSeenOnce) {
    const Octree tree = testing::random_tree({21, 17, 30}, 9);
    const int d = tree.depth();
    for_each_minimal_edge(tree, [&](const MinimalEdge& e) {
        for (int s = 0; s < 4; ++s) {
            if (!e.leaves[s]) continue;
            const bool twice = e.leaves[(s + 1) % 4] == e.leaves[s] ||
                               e.leaves[(s + 3) % 4] == e.leaves[s];
            const CellKey k = tree.leaf(*e.leaves[s]);
            const int edge = slot_edge_index(e.axis, s);
            const int a = edge / 4;
            const int u = (a + 1) % 3, v = (a + 2) % 3;
            const IndexBox b = box_finest(k, d);
            const std::uint32_t eu = (edge & 1) ? b.max[u] : b.min[u];
            const std::uint32_t ev = (edge & 2) ? b.max[v] : b.min[v];
            const bool on_edge =
                eu == e.begin_finest[u] && ev == e.begin_finest[v];
            EXPECT_EQ(on_edge, !twice);
            EXPECT_LE(b.min[a], e.begin_finest[a]);
            EXPECT_GE(b.max[a], e.end_finest()[a]);
        }
    });
}

}  // namespace
}  // namespace isoray::octree
