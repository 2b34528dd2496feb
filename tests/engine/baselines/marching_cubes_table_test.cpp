#include "engine/baselines/marching_cubes_table.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <bit>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "engine/cell/cube.h"
#include "engine/mesh/indexed_mesh.h"
#include "tests/support/mesh_checks.h"

namespace isoray {
namespace {

// Directed segment between two cut edges (edge ids).
using Segment = std::pair<int, int>;

bool positive(int c, int corner) { return ((c >> corner) & 1) != 0; }

std::uint16_t expected_cut_edges(int c) {
    std::uint16_t mask = 0;
    for (int e = 0; e < 12; ++e)
        if (positive(c, cube::kEdgeCorners[e][0]) !=
            positive(c, cube::kEdgeCorners[e][1]))
            mask = std::uint16_t(mask | (1u << e));
    return mask;
}

// Bit f set iff edge e lies on face f (derived from kFaceCorners, not from
// face_edges, so that this test does not share the table's derivation).
int faces_of_edge(int e) {
    int mask = 0;
    for (int f = 0; f < 6; ++f) {
        int on_face = 0;
        for (int c : cube::kFaceCorners[f])
            on_face += (c == cube::kEdgeCorners[e][0] ||
                        c == cube::kEdgeCorners[e][1]);
        if (on_face == 2) mask |= 1 << f;
    }
    return mask;
}

// The face shared by two edges, or -1.
int common_face(int a, int b) {
    const int m = faces_of_edge(a) & faces_of_edge(b);
    return m == 0 ? -1 : std::countr_zero(unsigned(m));
}

std::vector<std::array<int, 3>> triangles_of(const McCase& mc) {
    std::vector<std::array<int, 3>> tris;
    for (int t = 0; t < mc.n_triangles; ++t)
        tris.push_back(
            {mc.triangles[t][0], mc.triangles[t][1], mc.triangles[t][2]});
    return tris;
}

// Directed triangle edges with their use count.
std::map<Segment, int> directed_edge_uses(const McCase& mc) {
    std::map<Segment, int> uses;
    for (const auto& t : triangles_of(mc))
        for (int i = 0; i < 3; ++i) ++uses[{t[i], t[(i + 1) % 3]}];
    return uses;
}

// Triangle edges used once, grouped by the face their two cut edges share.
std::array<std::set<Segment>, 6> boundary_segments(const McCase& mc) {
    std::array<std::set<Segment>, 6> by_face;
    const auto uses = directed_edge_uses(mc);
    for (const auto& [s, n] : uses) {
        const bool reverse_used = uses.count({s.second, s.first}) != 0;
        if (n == 1 && !reverse_used) {
            const int f = common_face(s.first, s.second);
            if (f >= 0) by_face[f].insert(s);
        }
    }
    return by_face;
}

std::set<Segment> undirected(const std::set<Segment>& s) {
    std::set<Segment> u;
    for (auto [a, b] : s) u.insert({std::min(a, b), std::max(a, b)});
    return u;
}

// Face-local rule, written independently of the table builder: with 2 cut
// edges the face has one segment; with 4 (ambiguous) each positive corner is
// cut off by joining the two cut edges that meet at it.
std::set<Segment> rule_segments(int c, int f) {
    std::vector<int> cut;
    for (int e = 0; e < 12; ++e)
        if ((faces_of_edge(e) >> f & 1) && (expected_cut_edges(c) >> e & 1))
            cut.push_back(e);
    std::set<Segment> s;
    if (cut.size() == 2) s.insert({cut[0], cut[1]});
    if (cut.size() == 4) {
        for (int a : cut)
            for (int b : cut) {
                if (a >= b) continue;
                for (int corner : cube::kEdgeCorners[a])
                    if (positive(c, corner) &&
                        (corner == cube::kEdgeCorners[b][0] ||
                         corner == cube::kEdgeCorners[b][1]))
                        s.insert({a, b});
            }
    }
    return s;
}

Eigen::Vector3d corner_position(int c) {
    const auto& o = cube::kCornerOffset[c];
    return Eigen::Vector3d(o[0], o[1], o[2]);
}

Eigen::Vector3d edge_midpoint(int e) {
    return 0.5 * (corner_position(cube::kEdgeCorners[e][0]) +
                  corner_position(cube::kEdgeCorners[e][1]));
}

TEST(MarchingCubesTable, TrivialCasesHaveNoTriangles) {
    EXPECT_EQ(marching_cubes_table()[0].n_triangles, 0);
    EXPECT_EQ(marching_cubes_table()[255].n_triangles, 0);
    EXPECT_EQ(marching_cubes_table()[0].n_loops, 0);
    EXPECT_EQ(marching_cubes_table()[255].n_loops, 0);
}

TEST(MarchingCubesTable, TrianglesUseExactlyTheCutEdges) {
    for (int c = 0; c < 256; ++c) {
        SCOPED_TRACE("case " + std::to_string(c));
        const McCase& mc = marching_cubes_table()[c];
        EXPECT_EQ(mc.cut_edges, expected_cut_edges(c));
        std::uint16_t used = 0;
        for (const auto& t : triangles_of(mc))
            for (int e : t) {
                ASSERT_GE(e, 0);
                ASSERT_LT(e, 12);
                used = std::uint16_t(used | (1u << e));
            }
        EXPECT_EQ(used, expected_cut_edges(c));
    }
}

TEST(MarchingCubesTable, UnusedSlotsAreMinusOneAndTheTriangleBoundIsTight) {
    int most = 0;
    for (int c = 0; c < 256; ++c) {
        const McCase& mc = marching_cubes_table()[c];
        most = std::max(most, int(mc.n_triangles));
        for (int t = mc.n_triangles; t < kMcMaxTriangles; ++t)
            for (int v : mc.triangles[t]) EXPECT_EQ(v, -1) << "case " << c;
        const int n_loop_edges = mc.loop_begin[mc.n_loops];
        for (int i = n_loop_edges; i < 12; ++i)
            EXPECT_EQ(mc.loop_edges[i], -1) << "case " << c;
    }
    EXPECT_EQ(most, kMcMaxTriangles);
}

TEST(MarchingCubesTable, TrianglesHaveThreeDistinctEdges) {
    for (int c = 0; c < 256; ++c)
        for (const auto& t : triangles_of(marching_cubes_table()[c]))
            EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
                << "case " << c;
}

// Every triangle edge on a cell face is a boundary segment used by one
// triangle; every other one is an interior diagonal used by two triangles in
// opposite directions. So each case is a set of discs whose boundary lies in
// the cell faces.
TEST(MarchingCubesTable, TrianglesFormClosedPolygonsRelativeToTheCellBoundary) {
    for (int c = 0; c < 256; ++c) {
        SCOPED_TRACE("case " + std::to_string(c));
        const auto uses = directed_edge_uses(marching_cubes_table()[c]);
        for (const auto& [s, n] : uses) {
            const auto back = uses.find({s.second, s.first});
            const int n_back = back == uses.end() ? 0 : back->second;
            if (common_face(s.first, s.second) >= 0) {
                EXPECT_EQ(n, 1) << s.first << "->" << s.second;
                EXPECT_EQ(n_back, 0) << s.first << "->" << s.second;
            } else {
                EXPECT_EQ(n, 1) << s.first << "->" << s.second;
                EXPECT_EQ(n_back, 1) << s.first << "->" << s.second;
            }
        }
    }
}

TEST(MarchingCubesTable,
     BoundarySegmentsFollowThePositiveCornersSeparatedRule) {
    for (int c = 0; c < 256; ++c) {
        const auto by_face = boundary_segments(marching_cubes_table()[c]);
        for (int f = 0; f < 6; ++f)
            EXPECT_EQ(undirected(by_face[f]), rule_segments(c, f))
                << "case " << c << " face " << f;
    }
}

// For every pair of cases that agree on the 4 corners of a shared face (A's
// high face along an axis is B's low face), both cells cut that face with the
// same segments, traversed in opposite directions: no crack, no flip.
TEST(MarchingCubesTable, NeighbouringCellsAgreeOnEverySharedFace) {
    std::array<std::array<std::set<Segment>, 6>, 256> segments;
    for (int c = 0; c < 256; ++c)
        segments[c] = boundary_segments(marching_cubes_table()[c]);

    int pairs_checked = 0;
    for (int axis = 0; axis < 3; ++axis) {
        const int face_a = 2 * axis + 1, face_b = 2 * axis;
        // Corner of B at the same place as corner c of A's high face.
        auto to_b = [&](int c) {
            auto o = cube::kCornerOffset[c];
            o[axis] = 0;
            return cube::corner_at(o[0], o[1], o[2]);
        };
        auto edge_to_b = [&](int e) {
            return cube::edge_between(to_b(cube::kEdgeCorners[e][0]),
                                      to_b(cube::kEdgeCorners[e][1]));
        };
        for (int ca = 0; ca < 256; ++ca) {
            for (int cb = 0; cb < 256; ++cb) {
                bool same_face_signs = true;
                for (int corner : cube::kFaceCorners[face_a])
                    same_face_signs &=
                        positive(ca, corner) == positive(cb, to_b(corner));
                if (!same_face_signs) continue;
                std::set<Segment> mapped_reversed;
                for (auto [from, to] : segments[ca][face_a])
                    mapped_reversed.insert({edge_to_b(to), edge_to_b(from)});
                EXPECT_EQ(mapped_reversed, segments[cb][face_b])
                    << "axis " << axis << " cases " << ca << " | " << cb;
                ++pairs_checked;
            }
        }
    }
    // 3 axes × 256 cases of A × 2^4 free corners of B.
    EXPECT_EQ(pairs_checked, 3 * 256 * 16);
}

// Closing each case with the face patches of its positive corners (faces
// counter-clockwise seen from outside the cell) must give a closed,
// consistently oriented surface around the positive part of the cell; this
// holds only if the triangles face away from the positive corners. The same
// for the negative side with the triangles reversed. Positions: corners and
// edge midpoints of the unit cube.
class CellClosure {
public:
    explicit CellClosure(int c) : c_(c) {
        for (int corner = 0; corner < 8; ++corner)
            mesh_.points_world.push_back(corner_position(corner));
        for (int e = 0; e < 12; ++e)
            mesh_.points_world.push_back(edge_midpoint(e));
    }

    IndexedMesh build(bool positive_side) {
        IndexedMesh m = mesh_;
        for (const auto& t : triangles_of(marching_cubes_table()[c_])) {
            std::array<std::uint32_t, 3> tri = {edge_id(t[0]), edge_id(t[1]),
                                                edge_id(t[2])};
            if (!positive_side) std::swap(tri[1], tri[2]);
            m.triangles.push_back(tri);
        }
        for (int f = 0; f < 6; ++f)
            for (const auto& patch : face_patches(f, positive_side))
                for (std::size_t i = 1; i + 1 < patch.size(); ++i)
                    m.triangles.push_back({patch[0], patch[i], patch[i + 1]});
        return m;
    }

private:
    static std::uint32_t edge_id(int e) { return std::uint32_t(8 + e); }

    // Corners of face f, counter-clockwise seen from outside.
    static std::array<int, 4> outward_corners(int f) {
        std::array<int, 4> fc = cube::kFaceCorners[f];
        const Eigen::Vector3d n =
            (corner_position(fc[1]) - corner_position(fc[0]))
                .cross(corner_position(fc[2]) - corner_position(fc[1]));
        const Eigen::Vector3d centre = Eigen::Vector3d::Constant(0.5);
        if (n.dot(corner_position(fc[0]) - centre) < 0) std::swap(fc[1], fc[3]);
        return fc;
    }

    // Polygons covering the part of face f on one side: walk the face's
    // boundary (corners and cut points) and keep the points of that side.
    // An ambiguous face's positive corners are separate triangles (the
    // table's rule), its negative part one hexagon.
    std::vector<std::vector<std::uint32_t>> face_patches(int f,
                                                         bool side) const {
        const auto fc = outward_corners(f);
        std::vector<std::uint32_t> ring;
        std::vector<int> ring_sign;  // +1, −1 corner; 0 cut point
        int n_cut = 0;
        for (int i = 0; i < 4; ++i) {
            const int a = fc[i], b = fc[(i + 1) % 4];
            ring.push_back(std::uint32_t(a));
            ring_sign.push_back(positive(c_, a) ? 1 : -1);
            if (positive(c_, a) != positive(c_, b)) {
                ring.push_back(edge_id(cube::edge_between(a, b)));
                ring_sign.push_back(0);
                ++n_cut;
            }
        }
        const int keep = side ? 1 : -1;
        const int n = int(ring.size());
        std::vector<std::vector<std::uint32_t>> patches;
        if (n_cut == 4 && side) {
            for (int i = 0; i < n; ++i)
                if (ring_sign[i] == 1)
                    patches.push_back(
                        {ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]});
            return patches;
        }
        std::vector<std::uint32_t> patch;
        bool has_side_corner = false;
        for (int i = 0; i < n; ++i) {
            if (ring_sign[i] == -keep) continue;
            patch.push_back(ring[i]);
            has_side_corner |= ring_sign[i] == keep;
        }
        if (has_side_corner) patches.push_back(patch);
        return patches;
    }

    int c_;
    IndexedMesh mesh_;
};

TEST(MarchingCubesTable,
     ClosingEachCaseWithItsFacePatchesGivesOutwardSurfaces) {
    for (int c = 1; c < 255; ++c) {
        SCOPED_TRACE("case " + std::to_string(c));
        CellClosure closure(c);
        const IndexedMesh pos = closure.build(true);
        const IndexedMesh neg = closure.build(false);
        EXPECT_TRUE(test::is_closed(pos)) << test::describe(pos);
        EXPECT_TRUE(test::is_two_manifold(pos)) << test::describe(pos);
        EXPECT_TRUE(test::is_closed(neg)) << test::describe(neg);
        EXPECT_TRUE(test::is_two_manifold(neg)) << test::describe(neg);
        const double v_pos = test::signed_enclosed_volume(pos);
        const double v_neg = test::signed_enclosed_volume(neg);
        EXPECT_GT(v_pos, 0.0);
        EXPECT_GT(v_neg, 0.0);
        // The two parts tile the unit cell.
        EXPECT_NEAR(v_pos + v_neg, 1.0, 1e-12);
    }
}

// The 8 cases with one positive corner and the 8 with one negative corner:
// a single triangle whose normal points away from the positive side.
TEST(MarchingCubesTable, SingleCornerTrianglesFaceTheNegativeSide) {
    for (int corner = 0; corner < 8; ++corner) {
        for (bool lone_positive : {true, false}) {
            const int c = lone_positive ? (1 << corner) : (255 ^ (1 << corner));
            SCOPED_TRACE("case " + std::to_string(c));
            const McCase& mc = marching_cubes_table()[c];
            ASSERT_EQ(mc.n_triangles, 1);
            const auto& t = mc.triangles[0];
            const Eigen::Vector3d a = edge_midpoint(t[0]);
            const Eigen::Vector3d n =
                (edge_midpoint(t[1]) - a).cross(edge_midpoint(t[2]) - a);
            const Eigen::Vector3d towards_corner = corner_position(corner) - a;
            // Lone positive corner: normal away from it; lone negative
            // corner: normal towards it.
            EXPECT_EQ(n.dot(towards_corner) < 0, lone_positive);
        }
    }
}

TEST(MarchingCubesTable, ComplementaryCasesCutTheSameEdges) {
    for (int c = 0; c < 256; ++c)
        EXPECT_EQ(marching_cubes_table()[c].cut_edges,
                  marching_cubes_table()[255 - c].cut_edges)
            << "case " << c;
}

// Without an ambiguous face the rule plays no part, so the complement is the
// same surface with the sides swapped: every segment reversed.
TEST(MarchingCubesTable, ComplementOfAnUnambiguousCaseReversesItsSegments) {
    int unambiguous = 0;
    for (int c = 0; c < 256; ++c) {
        bool ambiguous = false;
        for (int f = 0; f < 6; ++f)
            ambiguous |= rule_segments(c, f).size() == 2;
        if (ambiguous) continue;
        ++unambiguous;
        const auto s = boundary_segments(marching_cubes_table()[c]);
        const auto s_complement =
            boundary_segments(marching_cubes_table()[255 - c]);
        for (int f = 0; f < 6; ++f) {
            std::set<Segment> reversed;
            for (auto [a, b] : s[f]) reversed.insert({b, a});
            EXPECT_EQ(reversed, s_complement[f])
                << "case " << c << " face " << f;
        }
    }
    EXPECT_GT(unambiguous, 0);
}

// Loops partition the cut edges, consecutive loop edges share a face, and
// each loop of n edges gives n − 2 triangles over its own edges.
TEST(MarchingCubesTable, LoopsPartitionTheCutEdgesAndTriangulateEachLoop) {
    for (int c = 0; c < 256; ++c) {
        SCOPED_TRACE("case " + std::to_string(c));
        const McCase& mc = marching_cubes_table()[c];
        ASSERT_LE(mc.n_loops, kMcMaxLoops);
        EXPECT_EQ(mc.loop_begin[0], 0);
        std::uint16_t seen = 0;
        std::vector<int> loop_of(12, -1);
        int expected_triangles = 0;
        for (int l = 0; l < mc.n_loops; ++l) {
            const int b = mc.loop_begin[l], e = mc.loop_begin[l + 1];
            ASSERT_GE(e - b, 3);
            expected_triangles += e - b - 2;
            for (int i = b; i < e; ++i) {
                const int edge = mc.loop_edges[i];
                const int next = mc.loop_edges[i + 1 < e ? i + 1 : b];
                EXPECT_EQ((seen >> edge) & 1, 0) << "edge " << edge;
                seen = std::uint16_t(seen | (1u << edge));
                loop_of[edge] = l;
                EXPECT_GE(common_face(edge, next), 0) << edge << " -> " << next;
            }
        }
        EXPECT_EQ(seen, mc.cut_edges);
        EXPECT_EQ(mc.n_triangles, expected_triangles);
        for (const auto& t : triangles_of(mc)) {
            EXPECT_EQ(loop_of[t[0]], loop_of[t[1]]);
            EXPECT_EQ(loop_of[t[0]], loop_of[t[2]]);
        }
    }
}

}  // namespace
}  // namespace isoray
