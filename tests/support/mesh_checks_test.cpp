#include "tests/support/mesh_checks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace isoray::test {
namespace {

// The unit right tetrahedron, faces counter-clockwise seen from outside.
IndexedMesh tetrahedron(
    const Eigen::Vector3d& shift = Eigen::Vector3d::Zero()) {
    IndexedMesh m;
    m.points_world = {
        shift + Eigen::Vector3d(0, 0, 0), shift + Eigen::Vector3d(1, 0, 0),
        shift + Eigen::Vector3d(0, 1, 0), shift + Eigen::Vector3d(0, 0, 1)};
    m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    return m;
}

// Appends `b` to `a`, renumbering b's vertices.
IndexedMesh disjoint_union(IndexedMesh a, const IndexedMesh& b) {
    const auto offset = std::uint32_t(a.points_world.size());
    a.points_world.insert(a.points_world.end(), b.points_world.begin(),
                          b.points_world.end());
    for (auto t : b.triangles) {
        for (auto& v : t) v += offset;
        a.triangles.push_back(t);
    }
    for (auto q : b.quads) {
        for (auto& v : q) v += offset;
        a.quads.push_back(q);
    }
    return a;
}

// The unit cube as 6 quads, counter-clockwise seen from outside.
IndexedMesh unit_cube() {
    IndexedMesh m;
    for (int c = 0; c < 8; ++c)
        m.points_world.push_back(
            Eigen::Vector3d(c & 1, (c >> 1) & 1, (c >> 2) & 1));
    m.quads = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
               {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    return m;
}

// An n × n quad torus (V = n², E = 2n², F = n², so χ = 0).
IndexedMesh quad_torus(int n) {
    IndexedMesh m;
    const double big_r = 2.0, r = 0.5;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const double u = 2 * std::numbers::pi * i / n;
            const double v = 2 * std::numbers::pi * j / n;
            m.points_world.push_back(Eigen::Vector3d(
                (big_r + r * std::cos(v)) * std::cos(u),
                (big_r + r * std::cos(v)) * std::sin(u), r * std::sin(v)));
        }
    auto id = [n](int i, int j) {
        return std::uint32_t(((i + n) % n) * n + (j + n) % n);
    };
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            m.quads.push_back(
                {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    return m;
}

TEST(MeshChecks, TetrahedronIsAClosedTwoManifoldSphere) {
    const IndexedMesh m = tetrahedron();
    EXPECT_TRUE(is_closed(m));
    EXPECT_TRUE(is_two_manifold(m));
    EXPECT_EQ(boundary_edge_count(m), 0u);
    EXPECT_EQ(euler_characteristic(m), 2);
    EXPECT_EQ(connected_components(m), 1u);
    EXPECT_EQ(degenerate_face_count(m), 0u);
    EXPECT_EQ(duplicate_face_count(m), 0u);
    EXPECT_EQ(coincident_vertex_count(m), 0u);
    // Three right triangles of area 1/2 and an equilateral one of side √2.
    EXPECT_DOUBLE_EQ(surface_area(m), 1.5 + std::sqrt(3.0) / 2.0);
    EXPECT_DOUBLE_EQ(signed_enclosed_volume(m), 1.0 / 6.0);
}

TEST(MeshChecks, ReversingEveryFaceNegatesTheVolumeOnly) {
    IndexedMesh m = tetrahedron();
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
    EXPECT_TRUE(is_two_manifold(m));
    EXPECT_DOUBLE_EQ(signed_enclosed_volume(m), -1.0 / 6.0);
}

TEST(MeshChecks, VolumeOfAClosedMeshDoesNotDependOnItsPosition) {
    EXPECT_NEAR(signed_enclosed_volume(tetrahedron({10, -20, 30})), 1.0 / 6.0,
                1e-12);
}

TEST(MeshChecks, OneFlippedFaceBreaksOrientationButNotClosedness) {
    IndexedMesh m = tetrahedron();
    std::swap(m.triangles[3][1], m.triangles[3][2]);
    EXPECT_TRUE(is_closed(m));
    EXPECT_FALSE(is_two_manifold(m));
    EXPECT_EQ(non_manifold_edge_count(m), 3u);
}

TEST(MeshChecks, QuadCubeHasAreaSixVolumeOneAndChiTwo) {
    const IndexedMesh m = unit_cube();
    EXPECT_TRUE(is_closed(m));
    EXPECT_TRUE(is_two_manifold(m));
    EXPECT_EQ(euler_characteristic(m), 2);
    EXPECT_DOUBLE_EQ(surface_area(m), 6.0);
    EXPECT_DOUBLE_EQ(signed_enclosed_volume(m), 1.0);
}

TEST(MeshChecks, QuadTorusHasChiZero) {
    const IndexedMesh m = quad_torus(6);
    EXPECT_TRUE(is_closed(m));
    EXPECT_TRUE(is_two_manifold(m));
    EXPECT_EQ(euler_characteristic(m), 0);
    EXPECT_EQ(connected_components(m), 1u);
    EXPECT_GT(signed_enclosed_volume(m), 0.0);
}

TEST(MeshChecks, OpenSquareHasFourBoundaryEdgesAndChiOne) {
    IndexedMesh m;
    m.points_world = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    EXPECT_FALSE(is_closed(m));
    EXPECT_TRUE(is_two_manifold(m));
    EXPECT_EQ(boundary_edge_count(m), 4u);
    EXPECT_EQ(euler_characteristic(m), 1);
    EXPECT_DOUBLE_EQ(surface_area(m), 1.0);
}

TEST(MeshChecks, TetrahedraSharingOnlyAVertexAreNotAManifold) {
    IndexedMesh m = disjoint_union(tetrahedron(), tetrahedron({1, 0, 0}));
    // Weld the second tetrahedron's vertex 0 (at (1, 0, 0)) to the first
    // one's vertex 1: every edge is still used twice, but that vertex's link
    // is two separate cycles.
    for (auto& t : m.triangles)
        for (auto& v : t)
            if (v == 4) v = 1;
    EXPECT_TRUE(is_closed(m));
    EXPECT_FALSE(is_two_manifold(m));
    EXPECT_EQ(connected_components(m), 1u);
    // 7 referenced vertices − 12 edges + 8 faces.
    EXPECT_EQ(euler_characteristic(m), 3);
}

TEST(MeshChecks, ThreeFacesOnOneEdgeAreNotAManifold) {
    IndexedMesh m;
    m.points_world = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
    m.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
    EXPECT_FALSE(is_two_manifold(m));
    EXPECT_EQ(non_manifold_edge_count(m), 1u);
}

TEST(MeshChecks, DisjointTetrahedraAreTwoComponents) {
    const IndexedMesh m = disjoint_union(tetrahedron(), tetrahedron({5, 0, 0}));
    EXPECT_EQ(connected_components(m), 2u);
    EXPECT_EQ(euler_characteristic(m), 4);
    EXPECT_TRUE(is_two_manifold(m));
}

TEST(MeshChecks, UnreferencedVerticesDoNotCount) {
    IndexedMesh m = tetrahedron();
    m.points_world.push_back({7, 7, 7});
    EXPECT_EQ(euler_characteristic(m), 2);
    EXPECT_EQ(connected_components(m), 1u);
}

TEST(MeshChecks, DegenerateDuplicateAndCoincidentElementsAreCounted) {
    IndexedMesh m;
    m.points_world = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 0, 0}};
    m.triangles = {
        {0, 1, 2},  // collinear: zero area
        {0, 1, 1},  // repeated index
        {0, 1, 3},  // fine
        {3, 1, 0},  // same vertices as the previous one, reversed
        {1, 4, 3},  // vertices 1 and 4 coincide: zero area
    };
    EXPECT_EQ(degenerate_face_count(m), 3u);
    EXPECT_EQ(repeated_index_face_count(m), 1u);
    EXPECT_EQ(duplicate_face_count(m), 1u);
    EXPECT_EQ(coincident_vertex_count(m), 1u);
    EXPECT_FALSE(is_two_manifold(m));
}

TEST(MeshChecks, ThinButValidTriangleIsNotDegenerate) {
    IndexedMesh m;
    // Height 1e-6 over a unit base: area / longest² = 5e-7, far above the
    // tolerance.
    m.points_world = {{0, 0, 0}, {1, 0, 0}, {0.5, 1e-6, 0}};
    m.triangles = {{0, 1, 2}};
    EXPECT_EQ(degenerate_face_count(m), 0u);
}

TEST(MeshChecks, EmptyMeshIsTriviallyClosed) {
    const IndexedMesh m;
    EXPECT_TRUE(is_closed(m));
    EXPECT_TRUE(is_two_manifold(m));
    EXPECT_EQ(euler_characteristic(m), 0);
    EXPECT_EQ(connected_components(m), 0u);
}

}  // namespace
}  // namespace isoray::test
