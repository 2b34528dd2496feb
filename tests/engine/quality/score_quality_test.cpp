// score_quality: metrics on meshes whose answers are derivable by hand, and
// agreement with the independent oracle tests/support/mesh_checks.h.

#include "engine/quality/score_quality.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/baselines/marching_cubes.h"
#include "engine/quality/detail/scoring.h"
#include "engine/volume/generate_volume.h"
#include "engine/volume/volume.h"
#include "tests/support/mesh_checks.h"

namespace isoray {
namespace {

using Eigen::Vector3d;

// Regular tetrahedron on alternate corners of the cube [-1, 1]³ (all edges
// 2√2), faces counter-clockwise seen from outside.
IndexedMesh regular_tetrahedron() {
    IndexedMesh m;
    m.points_world = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
    m.triangles = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
    return m;
}

// Regular octahedron with vertices ±e_x, ±e_y, ±e_z, outward faces.
IndexedMesh regular_octahedron() {
    IndexedMesh m;
    m.points_world = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0},
                      {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    m.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                   {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    return m;
}

// Unit cube surface as 6 outward quads.
IndexedMesh cube_surface() {
    IndexedMesh m;
    for (int z = 0; z < 2; ++z)
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 2; ++x) m.points_world.emplace_back(x, y, z);
    // Vertex index = x + 2y + 4z.
    m.quads = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
               {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    return m;
}

QualityParams no_self() { return {.check_self_intersections = false}; }

void expect_oracle_agreement(const IndexedMesh& m, const QualityReport& r) {
    const TopologyReport& t = r.topology;
    EXPECT_EQ(t.referenced_vertices, test::referenced_vertex_count(m));
    EXPECT_EQ(t.edges, test::edge_uses(m).size());
    EXPECT_EQ(t.boundary_edges, test::boundary_edge_count(m));
    EXPECT_EQ(t.non_manifold_edges + t.inconsistently_oriented_edges,
              test::non_manifold_edge_count(m));
    EXPECT_EQ(t.euler_characteristic, test::euler_characteristic(m));
    EXPECT_EQ(t.components, test::connected_components(m));
    EXPECT_EQ(t.zero_area_faces, test::degenerate_face_count(m));
    EXPECT_EQ(t.duplicate_faces, test::duplicate_face_count(m));
    EXPECT_EQ(t.coincident_vertices, test::coincident_vertex_count(m));
    EXPECT_EQ(t.repeated_index_faces, test::repeated_index_face_count(m));
    EXPECT_EQ(t.is_oriented_two_manifold, test::is_two_manifold(m))
        << test::describe(m);
    EXPECT_NEAR(t.area_world, test::surface_area(m),
                1e-12 * (1.0 + test::surface_area(m)));
}

TEST(ScoreQuality, RegularTetrahedronIsEquilateralSphere) {
    const IndexedMesh m = regular_tetrahedron();
    const QualityReport r = score_quality(m);
    EXPECT_EQ(r.topology.vertices, 4u);
    EXPECT_EQ(r.topology.edges, 6u);
    EXPECT_EQ(r.topology.faces, 4u);
    EXPECT_EQ(r.topology.euler_characteristic, 2);
    ASSERT_TRUE(r.topology.genus.has_value());
    EXPECT_EQ(*r.topology.genus, 0);
    EXPECT_TRUE(r.topology.is_closed);
    EXPECT_EQ(r.topology.components, 1u);
    EXPECT_EQ(r.topology.boundary_loops, 0u);
    // Every angle of an equilateral triangle is 60°.
    EXPECT_NEAR(r.shape.min_angle_deg.min, 60.0, 1e-9);
    EXPECT_NEAR(r.shape.max_angle_deg.max, 60.0, 1e-9);
    EXPECT_NEAR(r.shape.mean_ratio.min, 1.0, 1e-12);
    EXPECT_NEAR(r.shape.radius_ratio.min, 1.0, 1e-12);
    EXPECT_EQ(r.shape.percent_min_angle_below_30, 0.0);
    // Each vertex has 3 neighbours.
    ASSERT_EQ(r.shape.valence_histogram.size(), 4u);
    EXPECT_EQ(r.shape.valence_histogram[3], 4u);
    EXPECT_NEAR(r.shape.edge_length_voxels.min, 2.0 * std::sqrt(2.0), 1e-12);
    EXPECT_NEAR(r.shape.edge_length_voxels.max, 2.0 * std::sqrt(2.0), 1e-12);
    // Area: 4 equilateral triangles of side a = 2√2, √3/4 · a² each.
    EXPECT_NEAR(r.topology.area_world, 4 * std::sqrt(3.0) / 4 * 8, 1e-12);
    EXPECT_EQ(r.self_intersections.intersecting_face_pairs, 0u);
    expect_oracle_agreement(m, r);
}

TEST(ScoreQuality, RegularOctahedronHasValenceFourAnd60DegreeAngles) {
    const IndexedMesh m = regular_octahedron();
    const QualityReport r = score_quality(m);
    // V − E + F = 6 − 12 + 8.
    EXPECT_EQ(r.topology.edges, 12u);
    EXPECT_EQ(r.topology.euler_characteristic, 2);
    EXPECT_EQ(r.topology.genus, 0);
    EXPECT_NEAR(r.shape.min_angle_deg.min, 60.0, 1e-9);
    EXPECT_NEAR(r.shape.max_angle_deg.max, 60.0, 1e-9);
    EXPECT_NEAR(r.shape.mean_ratio.mean, 1.0, 1e-12);
    ASSERT_EQ(r.shape.valence_histogram.size(), 5u);
    EXPECT_EQ(r.shape.valence_histogram[4], 6u);
    EXPECT_EQ(r.self_intersections.intersecting_face_pairs, 0u);
    expect_oracle_agreement(m, r);
}

TEST(ScoreQuality, CubeSurfaceHasEulerTwoAndRightIsoscelesHalves) {
    const IndexedMesh m = cube_surface();
    const QualityReport r = score_quality(m);
    // V − E + F = 8 − 12 + 6.
    EXPECT_EQ(r.topology.edges, 12u);
    EXPECT_EQ(r.topology.euler_characteristic, 2);
    EXPECT_EQ(r.topology.genus, 0);
    EXPECT_TRUE(r.topology.is_closed);
    // Each unit square splits into two right isosceles triangles: angles
    // 45°, 45°, 90°; mean ratio 4√3·(1/2) / (1 + 1 + 2) = √3/2; radius ratio
    // 2r/R with r = (1/2)/((2 + √2)/2), R = √2/2, i.e. 2(√2 − 1).
    EXPECT_EQ(r.shape.triangles, 12u);
    EXPECT_NEAR(r.shape.min_angle_deg.min, 45.0, 1e-9);
    EXPECT_NEAR(r.shape.min_angle_deg.max, 45.0, 1e-9);
    EXPECT_NEAR(r.shape.max_angle_deg.median, 90.0, 1e-9);
    EXPECT_NEAR(r.shape.mean_ratio.mean, std::sqrt(3.0) / 2, 1e-12);
    EXPECT_NEAR(r.shape.radius_ratio.mean, 2 * (std::sqrt(2.0) - 1), 1e-12);
    EXPECT_EQ(r.shape.valence_histogram[3], 8u);
    EXPECT_NEAR(r.topology.area_world, 6.0, 1e-12);
    EXPECT_EQ(r.self_intersections.intersecting_face_pairs, 0u);
    expect_oracle_agreement(m, r);
}

TEST(ScoreQuality, OpenSquareHasOneBoundaryLoop) {
    IndexedMesh m;
    m.points_world = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    const QualityReport r = score_quality(m);
    EXPECT_EQ(r.topology.boundary_edges, 4u);
    EXPECT_EQ(r.topology.boundary_loops, 1u);
    EXPECT_FALSE(r.topology.is_closed);
    // χ = 4 − 5 + 2 = 1 = 2 − 2g − b with b = 1: a disc, g = 0.
    EXPECT_EQ(r.topology.euler_characteristic, 1);
    EXPECT_EQ(r.topology.genus, 0);
    expect_oracle_agreement(m, r);
}

TEST(ScoreQuality, ThreeTrianglesOnOneEdgeMakeOneNonManifoldEdge) {
    IndexedMesh m;
    m.points_world = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}};
    m.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
    const QualityReport r = score_quality(m);
    EXPECT_EQ(r.topology.non_manifold_edges, 1u);
    EXPECT_EQ(r.topology.boundary_edges, 6u);
    EXPECT_FALSE(r.topology.is_oriented_two_manifold);
    EXPECT_FALSE(r.topology.genus.has_value());
    EXPECT_EQ(r.self_intersections.intersecting_face_pairs, 0u);
    expect_oracle_agreement(m, r);
}

TEST(ScoreQuality, RepeatedFaceIsOneDuplicate) {
    IndexedMesh m = regular_tetrahedron();
    m.triangles.push_back({2, 1, 0});  // face 0 again, reversed
    const QualityReport r = score_quality(m);
    EXPECT_EQ(r.topology.duplicate_faces, 1u);
    // Face 0's three edges are now used three times.
    EXPECT_EQ(r.topology.non_manifold_edges, 3u);
    expect_oracle_agreement(m, r);
}

TEST(ScoreQuality, TwoTrianglesSharingOnlyAVertexPinchIt) {
    IndexedMesh m;
    m.points_world = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
    m.triangles = {{0, 1, 2}, {0, 3, 4}};
    const QualityReport r = score_quality(m);
    EXPECT_EQ(r.topology.non_manifold_vertices, 1u);
    EXPECT_EQ(r.topology.components, 1u);
    EXPECT_EQ(r.topology.boundary_loops, 1u);  // both triangles meet at 0
    expect_oracle_agreement(m, r);
}

TEST(ScoreQuality, DegenerateElementsAreCounted) {
    IndexedMesh m;
    m.points_world = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {1, 0, 0}, {5, 5, 5}};
    m.triangles = {{0, 1, 2},   // collinear: zero area
                   {0, 1, 1}};  // repeated index
    const QualityReport r = score_quality(m);
    EXPECT_EQ(r.topology.zero_area_faces, 2u);
    EXPECT_EQ(r.topology.repeated_index_faces, 1u);
    EXPECT_EQ(r.topology.coincident_vertices, 1u);  // 3 sits on 1
    EXPECT_EQ(r.topology.isolated_vertices, 2u);    // 3 and 4
    EXPECT_EQ(r.shape.min_angle_deg.max, 0.0);
    EXPECT_EQ(r.shape.percent_min_angle_below_1, 100.0);
    expect_oracle_agreement(m, r);
}

TEST(ScoreQuality, OutOfRangeIndexIsInvalidInput) {
    IndexedMesh m;
    m.points_world = {{0, 0, 0}};
    m.triangles = {{0, 0, 1}};
    EXPECT_THROW(score_quality(m), InvalidInput);
}

// Volume sampling a planar field f = x_world on [0, 4]³ with spacing 0.5
// (9³ samples): its trilinear interpolant is exactly f, the surface
// f = iso is the plane x = iso.
Volume planar_volume() {
    VolumeGeometry g;
    g.dims = Eigen::Vector3i::Constant(9);
    g.spacing_world = Vector3d::Constant(0.5);
    Volume v(g, DType::Float32);
    auto s = v.samples<float>();
    const VolumeView view = v.view();
    for (int k = 0; k < 9; ++k)
        for (int j = 0; j < 9; ++j)
            for (int i = 0; i < 9; ++i)
                s[view.index(i, j, k)] = float(0.5 * i);
    return v;
}

// Plane x = x0 over the whole box in (y, z), as an n × n grid of quads,
// counter-clockwise seen from −x (the negative side of f = x).
IndexedMesh plane_mesh(double x0, int n) {
    IndexedMesh m;
    const double step = 4.0 / n;
    for (int b = 0; b <= n; ++b)
        for (int a = 0; a <= n; ++a) m.points_world.emplace_back(x0, a * step, b * step);
    const auto id = [n](int a, int b) { return std::uint32_t(b * (n + 1) + a); };
    for (int b = 0; b < n; ++b)
        for (int a = 0; a < n; ++a)
            m.quads.push_back({id(a, b), id(a, b + 1), id(a + 1, b + 1), id(a + 1, b)});
    return m;
}

TEST(ScoreQuality, PlaneAtKnownDistanceFromPlanarField) {
    const Volume v = planar_volume();
    const double iso = 2.0, x0 = 2.15;  // 0.15 world = 0.3 voxel
    const double expected = 0.3;
    const IndexedMesh m = plane_mesh(x0, 8);
    const AnalyticField plane{
        .value = [](const Vector3d& p) { return p.x(); },
        .is_exact_sdf = true,
        .name = "plane"};
    AnalyticField plane_newton = plane;
    plane_newton.is_exact_sdf = false;
    for (const AnalyticField& field : {plane, plane_newton}) {
        SCOPED_TRACE(field.is_exact_sdf ? "exact SDF" : "Newton");
        const QualityReport r = score_quality(
            m, {.volume = v.view(), .isovalue = iso, .field = field});
        EXPECT_DOUBLE_EQ(r.voxel_world, 0.5);
        for (const auto* acc : {&*r.trilinear, &*r.analytic}) {
            ASSERT_NE(acc, nullptr);
            SCOPED_TRACE(acc->reference);
            EXPECT_NEAR(acc->vertex.max, expected, 1e-6);
            EXPECT_NEAR(acc->vertex.rms, expected, 1e-6);
            EXPECT_NEAR(acc->mesh_to_surface.mean, expected, 1e-6);
            EXPECT_NEAR(acc->mesh_to_surface.max, expected, 1e-6);
            // Surface samples: the crossings of the x-edges at x = 2, each
            // 0.3 voxel from the plane (the mesh covers the whole box).
            EXPECT_EQ(acc->surface_to_mesh.samples, 81u);
            EXPECT_NEAR(acc->surface_to_mesh.max, expected, 1e-6);
            EXPECT_NEAR(acc->two_sided.rms, expected, 1e-6);
            EXPECT_NEAR(acc->surface_to_mesh.p99, expected, 1e-6);
            EXPECT_NEAR(acc->mesh_to_surface.p99, expected, 1e-6);
            EXPECT_EQ(acc->vertex.failed, 0u);
            EXPECT_NEAR(acc->normal_deviation_deg.max, 0.0, 1e-3);
            EXPECT_EQ(acc->flipped_faces, 0u);
        }
    }
}

// The p99 by the nearest-rank rule, whatever the order of the distances:
// the ⌈0.99·n⌉-th smallest.
TEST(ScoreQuality, DistanceP99IsTheNearestRank) {
    std::vector<double> d;
    for (int i = 200; i >= 1; --i) d.push_back(0.01 * i);  // 0.01 … 2.00
    EXPECT_DOUBLE_EQ(detail::distance_stats(d, 0).p99, 1.98);  // rank 198
    d.resize(100);  // 2.00 … 1.01
    EXPECT_DOUBLE_EQ(detail::distance_stats(d, 0).p99, 1.99);  // rank 99
    d.resize(101);
    d.back() = 7.0;  // 2.00 … 1.01, 7: rank ⌈99.99⌉ = 100
    EXPECT_DOUBLE_EQ(detail::distance_stats(d, 0).p99, 2.0);
    EXPECT_DOUBLE_EQ(detail::distance_stats(d, 0).max, 7.0);
    EXPECT_DOUBLE_EQ(detail::distance_stats({0.25}, 0).p99, 0.25);
    EXPECT_EQ(detail::distance_stats({}, 0).p99, 0.0);
}

TEST(ScoreQuality, ReversedPlaneIsFlipped) {
    const Volume v = planar_volume();
    IndexedMesh m = plane_mesh(2.0, 2);
    for (auto& q : m.quads) std::swap(q[1], q[3]);
    const QualityReport r =
        score_quality(m, {.volume = v.view(), .isovalue = 2.0});
    EXPECT_EQ(r.trilinear->flipped_faces, r.shape.triangles);
    EXPECT_NEAR(r.trilinear->normal_deviation_deg.min, 180.0, 1e-3);
    EXPECT_NEAR(r.trilinear->vertex.max, 0.0, 1e-9);
}

TEST(ScoreQuality, CrossingTrianglesIntersect) {
    IndexedMesh m;
    m.points_world = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0},
                      {0.5, 0.5, -1}, {0.5, 0.5, 1}, {1.5, 1.5, 0}};
    m.triangles = {{0, 1, 2}, {3, 4, 5}};
    EXPECT_EQ(score_quality(m).self_intersections.intersecting_face_pairs, 1u);
}

TEST(ScoreQuality, TrianglesSharingAVertexIntersectOnlyBeyondIt) {
    IndexedMesh m;
    // Triangle 1 lies in z = 0; triangle 2 shares vertex 0 and pierces it.
    m.points_world = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0},
                      {1, 0.5, -1}, {1, 0.5, 1}};
    m.triangles = {{0, 1, 2}, {0, 3, 4}};
    EXPECT_EQ(score_quality(m).self_intersections.intersecting_face_pairs, 1u);
    // Tilted away so they touch at vertex 0 only.
    m.points_world[3] = {-1, -1, -1};
    m.points_world[4] = {-1, -1, 1};
    EXPECT_EQ(score_quality(m).self_intersections.intersecting_face_pairs, 0u);
}

TEST(ScoreQuality, FoldedEdgeNeighboursOverlap) {
    IndexedMesh m;
    // Two triangles on edge 0–1, both in z = 0 and on the same side.
    m.points_world = {{0, 0, 0}, {2, 0, 0}, {1, 1, 0}, {1, 2, 0}};
    m.triangles = {{0, 1, 2}, {1, 0, 3}};
    EXPECT_EQ(score_quality(m).self_intersections.intersecting_face_pairs, 1u);
    // Unfolded: the fourth vertex on the other side of the edge.
    m.points_world[3] = {1, -2, 0};
    EXPECT_EQ(score_quality(m).self_intersections.intersecting_face_pairs, 0u);
}

TEST(ScoreQuality, MarchingCubesSphereIsClosedAndOnTheTrilinearSurface) {
    const std::string spec = "gen:sphere:24";
    const GeneratedVolume g = generate_volume(spec);
    const IndexedMesh m = marching_cubes(g.volume.view(), {.isovalue = 0.0}).mesh;
    const QualityReport r =
        score_quality(m, {.volume = g.volume.view(),
                          .isovalue = 0.0,
                          .field = analytic_field_for(spec)});
    EXPECT_EQ(r.topology.euler_characteristic, 2);
    EXPECT_EQ(r.topology.genus, 0);
    EXPECT_EQ(r.self_intersections.intersecting_face_pairs, 0u);
    // MC vertices sit on grid edges, where the trilinear field is linear.
    EXPECT_LT(r.trilinear->vertex.max, 1e-6);
    EXPECT_EQ(r.trilinear->vertex.failed, 0u);
    EXPECT_LT(r.trilinear->two_sided.max, 0.5);
    ASSERT_TRUE(r.analytic.has_value());
    EXPECT_TRUE(r.analytic->exact_distance);
    EXPECT_LT(r.analytic->two_sided.max, 0.5);
    EXPECT_LT(r.analytic->normal_deviation_deg.mean, 10.0);
    EXPECT_EQ(r.analytic->flipped_faces, 0u);
    expect_oracle_agreement(m, r);
}

TEST(ScoreQuality, GyroidMarchingCubesAgreesWithOracle) {
    const GeneratedVolume g = generate_volume("gen:gyroid:20");
    const IndexedMesh m = marching_cubes(g.volume.view(), {.isovalue = 0.0}).mesh;
    const QualityReport r = score_quality(m, no_self());
    EXPECT_GT(r.topology.boundary_edges, 0u);
    expect_oracle_agreement(m, r);
}

TEST(ScoreQuality, SequentialAndParallelReportsAreIdentical) {
    const GeneratedVolume g = generate_volume("gen:torus:32");
    const IndexedMesh m = marching_cubes(g.volume.view(), {.isovalue = 0.0}).mesh;
    QualityParams p{.volume = g.volume.view(),
                    .isovalue = 0.0,
                    .field = analytic_field_for("gen:torus:32")};
    p.policy = ExecutionPolicy::Sequential;
    QualityReport a = score_quality(m, p);
    p.policy = ExecutionPolicy::Parallel;
    QualityReport b = score_quality(m, p);
    a.timings = {};
    b.timings = {};
    EXPECT_TRUE(a == b);
    EXPECT_EQ(a.topology.genus, 1);
}

TEST(ScoreQuality, AnalyticFieldsOfGenerators) {
    EXPECT_TRUE(analytic_field_for("gen:sphere:16")->is_exact_sdf);
    EXPECT_TRUE(analytic_field_for("gen:torus:16")->is_exact_sdf);
    EXPECT_FALSE(analytic_field_for("gen:gyroid:16")->is_exact_sdf);
    EXPECT_FALSE(analytic_field_for("gen:random:16").has_value());
    EXPECT_FALSE(analytic_field_for("volume.nhdr").has_value());
    const auto f = analytic_field_for("gen:sphere:16:r=0.5");
    EXPECT_NEAR(f->value(Vector3d(0.5, 0, 0)), 0.0, 1e-15);
}

}  // namespace
}  // namespace isoray
