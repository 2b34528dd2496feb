#include "engine/baselines/marching_cubes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <tuple>

#include "engine/baselines/marching_cubes_table.h"
#include "engine/volume/generate_volume.h"
#include "engine/io/read_volume.h"
#include "octree/parallel.h"
#include "tests/support/mesh_checks.h"

namespace isoray {
namespace {

using std::numbers::pi;

MarchingCubesResult extract(
    const GeneratedVolume& g,
    ExecutionPolicy policy = ExecutionPolicy::Parallel) {
    return marching_cubes(g.volume.view(),
                          {.isovalue = g.default_isovalue, .policy = policy});
}

// The 128³ sphere and torus are shared by several tests (built once: the
// checks on ~10⁵ triangles dominate a sanitizer run).
const MarchingCubesResult& sphere_128() {
    static const MarchingCubesResult r =
        extract(generate_volume("gen:sphere:128"));
    return r;
}

const MarchingCubesResult& torus_128() {
    static const MarchingCubesResult r =
        extract(generate_volume("gen:torus:128"));
    return r;
}

void expect_closed_two_manifold(const IndexedMesh& mesh) {
    EXPECT_TRUE(test::is_closed(mesh)) << test::describe(mesh);
    EXPECT_TRUE(test::is_two_manifold(mesh)) << test::describe(mesh);
}

// Cut grid edges counted by brute force (an edge is cut iff exactly one end
// is ≥ iso), independently of the extractor.
std::size_t cut_edge_count(const VolumeView& v, double iso) {
    std::size_t n = 0;
    const Eigen::Vector3i d = v.dims();
    for (int k = 0; k < d.z(); ++k)
        for (int j = 0; j < d.y(); ++j)
            for (int i = 0; i < d.x(); ++i)
                for (int axis = 0; axis < 3; ++axis) {
                    Eigen::Vector3i q(i, j, k);
                    ++q[axis];
                    if (q[axis] >= d[axis]) continue;
                    n += (v.value(i, j, k) >= iso) !=
                         (v.value(q.x(), q.y(), q.z()) >= iso);
                }
    return n;
}

// Every vertex lies on a cut grid edge, where the field interpolated
// linearly along the edge equals iso; distinct vertices lie on distinct
// edges, and every cut edge has one. A crossing within the tie fraction of
// a sample (a sample equal to iso, or nearly) is moved to that fraction, so
// no vertex sits on a sample.
void expect_vertices_on_cut_edges(const VolumeView& v, double iso,
                                  const IndexedMesh& mesh) {
    const Eigen::Vector3i d = v.dims();
    // The mesher's tie fraction: 64 float32 steps of the largest world
    // coordinate, in units of the finest spacing, at most 0.02.
    const Eigen::Vector3d far =
        v.to_world((d - Eigen::Vector3i::Ones()).cast<double>());
    const double h = v.geometry.spacing_world.cwiseAbs().minCoeff();
    const double largest = std::max(
        {v.geometry.origin_world.cwiseAbs().maxCoeff(), far.cwiseAbs().maxCoeff(), h});
    const double tie_fraction = std::min(0.02, 64 * 0x1p-24 * largest / h);
    std::set<std::tuple<int, int, int, int>> edges;
    std::size_t on_samples = 0;
    for (const Eigen::Vector3d& p : mesh.points_world) {
        const Eigen::Vector3d q = (p - v.geometry.origin_world)
                                      .cwiseQuotient(v.geometry.spacing_world);
        int axis = -1, n_fractional = 0;
        Eigen::Vector3i lo;
        for (int a = 0; a < 3; ++a) {
            const double r = std::round(q[a]);
            const bool fractional = std::abs(q[a] - r) > 1e-9;
            lo[a] = int(fractional ? std::floor(q[a]) : r);
            if (fractional) {
                axis = a;
                ++n_fractional;
            }
        }
        ASSERT_LE(n_fractional, 1)
            << "vertex off the grid lines: " << p.transpose();
        ASSERT_TRUE((lo.array() >= 0).all() && (lo.array() < d.array()).all())
            << p.transpose();
        if (n_fractional == 0) {
            ADD_FAILURE() << "vertex on a sample: " << p.transpose();
            ++on_samples;
            continue;
        }
        Eigen::Vector3i hi = lo;
        ++hi[axis];
        ASSERT_LT(hi[axis], d[axis]);
        const double a = v.value(lo.x(), lo.y(), lo.z());
        const double b = v.value(hi.x(), hi.y(), hi.z());
        EXPECT_NE(a >= iso, b >= iso) << "edge not cut at " << p.transpose();
        const double t = q[axis] - lo[axis];
        const double exact = (iso - a) / (b - a);
        if (exact >= tie_fraction && exact <= 1 - tie_fraction) {
            const double f = a + t * (b - a);
            EXPECT_NEAR(f, iso, 1e-12 * (std::abs(a) + std::abs(b) + std::abs(iso)))
                << p.transpose();
        } else {
            // A crossing at (or within tie_fraction of) a sample is kept
            // tie_fraction off it.
            EXPECT_NEAR(t, std::clamp(exact, tie_fraction, 1 - tie_fraction), 1e-9)
                << p.transpose();
        }
        EXPECT_TRUE(edges.insert({lo.x(), lo.y(), lo.z(), axis}).second)
            << "two vertices on one edge at " << p.transpose();
    }
    EXPECT_EQ(edges.size() + on_samples, cut_edge_count(v, iso));
}

TEST(MarchingCubes, SphereIsOneClosedTwoManifoldOfGenusZero) {
    const IndexedMesh& mesh = sphere_128().mesh;
    ASSERT_GT(mesh.triangles.size(), 0u);
    expect_closed_two_manifold(mesh);
    EXPECT_EQ(test::euler_characteristic(mesh), 2);
    EXPECT_EQ(test::connected_components(mesh), 1u);
    EXPECT_EQ(test::degenerate_face_count(mesh), 0u);
    EXPECT_EQ(test::duplicate_face_count(mesh), 0u);
    EXPECT_EQ(test::coincident_vertex_count(mesh), 0u);
}

TEST(MarchingCubes, SphereAreaAndVolumeMatchTheAnalyticValuesWithinOnePercent) {
    const double r = 0.8;  // the generator's default radius
    const IndexedMesh& mesh = sphere_128().mesh;
    const double area = 4.0 * pi * r * r;
    const double volume = 4.0 / 3.0 * pi * r * r * r;
    EXPECT_NEAR(test::surface_area(mesh), area, 0.01 * area);
    // Positive signed volume: normals point outward, from the positive
    // inside to the negative outside.
    EXPECT_GT(test::signed_enclosed_volume(mesh), 0.0);
    EXPECT_NEAR(test::signed_enclosed_volume(mesh), volume, 0.01 * volume);
}

TEST(MarchingCubes, TorusIsOneClosedTwoManifoldOfGenusOne) {
    const IndexedMesh& mesh = torus_128().mesh;
    ASSERT_GT(mesh.triangles.size(), 0u);
    expect_closed_two_manifold(mesh);
    EXPECT_EQ(test::euler_characteristic(mesh), 0);
    EXPECT_EQ(test::connected_components(mesh), 1u);
    EXPECT_EQ(test::degenerate_face_count(mesh), 0u);
}

TEST(MarchingCubes, TorusAreaAndVolumeMatchPappusWithinOnePercent) {
    const double big_r = 0.6, r = 0.25;  // the generator's defaults
    const IndexedMesh& mesh = torus_128().mesh;
    const double area = 4.0 * pi * pi * big_r * r;
    const double volume = 2.0 * pi * pi * big_r * r * r;
    EXPECT_NEAR(test::surface_area(mesh), area, 0.01 * area);
    EXPECT_NEAR(test::signed_enclosed_volume(mesh), volume, 0.01 * volume);
}

TEST(MarchingCubes, StatsCountTheMesh) {
    const MarchingCubesResult& r = sphere_128();
    EXPECT_EQ(r.stats.vertices, r.mesh.points_world.size());
    EXPECT_EQ(r.stats.triangles, r.mesh.triangles.size());
    EXPECT_TRUE(r.mesh.quads.empty());
    // Every active cell has between 1 and kMcMaxTriangles triangles.
    EXPECT_LE(r.stats.active_cells, r.stats.triangles);
    EXPECT_GE(r.stats.active_cells * kMcMaxTriangles, r.stats.triangles);
}

TEST(MarchingCubes, SphereVerticesLieOnCutEdgesWhereTheLinearFieldIsIso) {
    const GeneratedVolume g = generate_volume("gen:sphere:48");
    const MarchingCubesResult r = extract(g);
    expect_vertices_on_cut_edges(g.volume.view(), g.default_isovalue, r.mesh);
}

// Anisotropic spacing and an offset origin: vertices are in world units.
TEST(MarchingCubes, VerticesLieOnCutEdgesForAnisotropicSpacingAndOffsetOrigin) {
    for (int seed = 1; seed <= 5; ++seed) {
        GeneratedVolume g =
            generate_volume("gen:random:12:seed=" + std::to_string(seed));
        g.volume.geometry().spacing_world = Eigen::Vector3d(0.5, 1.25, 3.0);
        g.volume.geometry().origin_world = Eigen::Vector3d(-7.0, 2.5, 100.0);
        const MarchingCubesResult r = extract(g);
        SCOPED_TRACE("seed " + std::to_string(seed));
        ASSERT_GT(r.mesh.triangles.size(), 0u);
        expect_vertices_on_cut_edges(g.volume.view(), g.default_isovalue,
                                     r.mesh);
    }
}

// With a boundary layer below iso every surface is closed inside the volume,
// so every random sign pattern, ambiguous faces included, must give a closed
// 2-manifold enclosing a positive volume (normals outward).
TEST(MarchingCubes, RandomFieldsWithANegativeBorderAreClosedTwoManifolds) {
    for (int n : {3, 4, 5, 8, 12, 16}) {
        // Small volumes are nearly all ambiguous cells: many seeds there,
        // fewer where each volume already holds thousands of cells.
        const int seeds = n <= 5 ? 40 : 12;
        for (int seed = 1; seed <= seeds; ++seed) {
            const std::string spec = "gen:random:" + std::to_string(n) +
                                     ":seed=" + std::to_string(seed) +
                                     ":border=1";
            SCOPED_TRACE(spec);
            const GeneratedVolume g = generate_volume(spec);
            const IndexedMesh mesh = extract(g).mesh;
            if (n == 3) {
                // One interior sample: an octahedron or nothing.
                EXPECT_TRUE(mesh.triangles.size() == 0 ||
                            mesh.triangles.size() == 8);
            }
            if (mesh.triangles.empty()) continue;
            expect_closed_two_manifold(mesh);
            // Closed orientable surfaces have even χ.
            EXPECT_EQ(test::euler_characteristic(mesh) % 2, 0);
            EXPECT_GT(test::signed_enclosed_volume(mesh), 0.0);
        }
    }
}

// Random values on a box of unequal dims, zero on its boundary; std::mt19937
// raw output is fixed by the standard, so the volume is the same everywhere.
Volume random_box(const Eigen::Vector3i& dims, unsigned seed) {
    VolumeGeometry geometry;
    geometry.dims = dims;
    Volume v(geometry, DType::Float32);
    std::mt19937 rng(seed);
    const VolumeView view = v.view();
    for (int k = 0; k < dims.z(); ++k)
        for (int j = 0; j < dims.y(); ++j)
            for (int i = 0; i < dims.x(); ++i) {
                const float u = float(rng() >> 8) * 0x1p-24f;
                const bool border = i == 0 || j == 0 || k == 0 ||
                                    i + 1 == dims.x() || j + 1 == dims.y() ||
                                    k + 1 == dims.z();
                v.samples<float>()[view.index(i, j, k)] = border ? 0.0f : u;
            }
    return v;
}

// Unequal dims catch any mix-up of the x, y and z strides in the row
// bookkeeping.
TEST(MarchingCubes, BoxesOfUnequalDimsGiveClosedTwoManifoldsOnTheirCutEdges) {
    for (const Eigen::Vector3i& dims :
         {Eigen::Vector3i(13, 7, 5), Eigen::Vector3i(4, 17, 9),
          Eigen::Vector3i(6, 5, 21), Eigen::Vector3i(3, 3, 40)}) {
        for (unsigned seed = 1; seed <= 5; ++seed) {
            SCOPED_TRACE(std::to_string(dims.x()) + "x" +
                         std::to_string(dims.y()) + "x" +
                         std::to_string(dims.z()) + " seed " +
                         std::to_string(seed));
            const Volume v = random_box(dims, seed);
            const MarchingCubesResult r =
                marching_cubes(v.view(), {.isovalue = 0.5});
            ASSERT_GT(r.mesh.triangles.size(), 0u);
            expect_closed_two_manifold(r.mesh);
            EXPECT_GT(test::signed_enclosed_volume(r.mesh), 0.0);
            expect_vertices_on_cut_edges(v.view(), 0.5, r.mesh);
        }
    }
}

// Without the border, surfaces end on the volume's faces: the mesh is a
// 2-manifold whose boundary edges all lie in one face of the domain.
TEST(MarchingCubes, RandomFieldsWithoutBorderAreOpenOnlyOnTheVolumeFaces) {
    for (int seed = 1; seed <= 20; ++seed) {
        const std::string spec = "gen:random:10:seed=" + std::to_string(seed);
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        const IndexedMesh mesh = extract(g).mesh;
        ASSERT_GT(mesh.triangles.size(), 0u);
        EXPECT_TRUE(test::is_two_manifold(mesh)) << test::describe(mesh);
        EXPECT_GT(test::boundary_edge_count(mesh), 0u);
        const VolumeView view = g.volume.view();
        const Eigen::Vector3d lo = view.to_world(Eigen::Vector3d::Zero());
        const Eigen::Vector3d hi = view.to_world(
            (view.dims() - Eigen::Vector3i::Ones()).cast<double>());
        for (const auto& [edge, use] : test::edge_uses(mesh)) {
            if (use.count != 1) continue;
            const Eigen::Vector3d& a = mesh.points_world[edge.first];
            const Eigen::Vector3d& b = mesh.points_world[edge.second];
            bool on_a_face = false;
            for (int axis = 0; axis < 3; ++axis)
                for (double side : {lo[axis], hi[axis]})
                    on_a_face |= a[axis] == side && b[axis] == side;
            EXPECT_TRUE(on_a_face) << a.transpose() << " | " << b.transpose();
        }
    }
}

TEST(MarchingCubes, OutputIsBitIdenticalForAnyThreadCountAndPolicy) {
    for (const char* spec : {"gen:gyroid:64", "gen:random:40:seed=7"}) {
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        const MarchingCubesResult sequential =
            extract(g, ExecutionPolicy::Sequential);
        ASSERT_GT(sequential.mesh.triangles.size(), 0u);
        for (int threads : {1, 2, 0}) {
            SCOPED_TRACE("threads " + std::to_string(threads));
            const ThreadLimit limit(threads);
            const MarchingCubesResult parallel =
                extract(g, ExecutionPolicy::Parallel);
            EXPECT_TRUE(parallel.mesh == sequential.mesh);
            EXPECT_EQ(parallel.stats.active_cells,
                      sequential.stats.active_cells);
        }
    }
}

// One positive sample at the centre of a 3³ block of zeros, iso 0.5: each of
// its 6 grid edges is cut at its midpoint (t = (0.5 − 1) / (0 − 1)), and each
// of the 8 cells around it cuts off one corner with one triangle: an
// octahedron with vertices at distance a = 0.5, of volume 4/3 · a³.
TEST(MarchingCubes, SinglePositiveSampleGivesAnOctahedron) {
    VolumeGeometry geometry;
    geometry.dims = Eigen::Vector3i::Constant(3);
    Volume v(geometry, DType::Float32);
    v.samples<float>()[v.view().index(1, 1, 1)] = 1.0f;
    const MarchingCubesResult r = marching_cubes(v.view(), {.isovalue = 0.5});
    const IndexedMesh& mesh = r.mesh;
    EXPECT_EQ(mesh.points_world.size(), 6u);
    EXPECT_EQ(mesh.triangles.size(), 8u);
    EXPECT_EQ(r.stats.active_cells, 8u);
    expect_closed_two_manifold(mesh);
    EXPECT_EQ(test::euler_characteristic(mesh), 2);
    for (const Eigen::Vector3d& p : mesh.points_world)
        EXPECT_DOUBLE_EQ((p - Eigen::Vector3d::Ones()).norm(), 0.5);
    const double a = 0.5;
    EXPECT_DOUBLE_EQ(test::signed_enclosed_volume(mesh), 4.0 / 3.0 * a * a * a);
}

// One cell whose x = 0 corners are positive: the plane x = 1/2 across the
// cell, a unit square of 2 triangles with 4 boundary edges (χ = 1).
TEST(MarchingCubes, PlanarCutOfOneCellIsAUnitSquare) {
    VolumeGeometry geometry;
    geometry.dims = Eigen::Vector3i::Constant(2);
    Volume v(geometry, DType::Float64);
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 2; ++j)
            v.samples<double>()[v.view().index(0, j, k)] = 1.0;
    const MarchingCubesResult r = marching_cubes(v.view(), {.isovalue = 0.5});
    EXPECT_EQ(r.mesh.points_world.size(), 4u);
    EXPECT_EQ(r.mesh.triangles.size(), 2u);
    EXPECT_EQ(test::boundary_edge_count(r.mesh), 4u);
    EXPECT_EQ(test::euler_characteristic(r.mesh), 1);
    EXPECT_DOUBLE_EQ(test::surface_area(r.mesh), 1.0);
    for (const Eigen::Vector3d& p : r.mesh.points_world)
        EXPECT_DOUBLE_EQ(p.x(), 0.5);
    // Normals point from the positive x = 0 side towards +x.
    for (const auto& t : r.mesh.triangles) {
        const auto& P = r.mesh.points_world;
        EXPECT_GT((P[t[1]] - P[t[0]]).cross(P[t[2]] - P[t[0]]).x(), 0.0);
    }
}

// /work/shared/data/README.md lists VTK 9.1 vtkFlyingEdges3D's output on
// brainsmall, an independent extractor with the same vertex rule (one per cut
// edge, samples ≥ iso positive). On this volume the two case tables agree, so
// every figure must match; a change of the ambiguous-face rule may
// legitimately change components or χ, and then this test with it.
TEST(MarchingCubes, BrainsmallMatchesTheFlyingEdgesReferenceFigures) {
    struct Reference {
        double iso;
        std::size_t triangles, vertices, components, boundary_edges;
        long long chi;
        std::size_t zero_area_triangles;
    };
    const LoadedVolume v =
        read_volume(std::string(ISORAY_SHARED_DATA_DIR) + "/brainsmall.nhdr");
    // iso 30.5 is the skin; iso 30 equals 3,008 samples exactly. Flying
    // Edges puts the crossings next to those samples on them, 9,552
    // zero-area triangles at iso 30; isoray keeps them off (tie convention),
    // so its count is 0 where the other figures match.
    for (const Reference& ref :
         {Reference{30.5, 209814, 104932, 421, 78, -14, 0},
          Reference{30.0, 206142, 103020, 382, 78, -90, 0}}) {
        SCOPED_TRACE("iso " + std::to_string(ref.iso));
        const MarchingCubesResult r =
            marching_cubes(v.volume.view(), {.isovalue = ref.iso});
        EXPECT_EQ(r.stats.triangles, ref.triangles);
        EXPECT_EQ(r.stats.vertices, ref.vertices);
        std::size_t boundary = 0, non_manifold = 0;
        const auto uses = test::edge_uses(r.mesh);
        for (const auto& [edge, use] : uses) {
            boundary += use.count == 1;
            non_manifold +=
                use.count > 2 || (use.count == 2 && use.forward != 1);
        }
        EXPECT_EQ(boundary, ref.boundary_edges);
        EXPECT_EQ(non_manifold, 0u);
        EXPECT_EQ(
            static_cast<long long>(test::referenced_vertex_count(r.mesh)) -
                static_cast<long long>(uses.size()) +
                static_cast<long long>(r.mesh.face_count()),
            ref.chi);
        EXPECT_EQ(test::connected_components(r.mesh), ref.components);
        EXPECT_EQ(test::degenerate_face_count(r.mesh), ref.zero_area_triangles);
    }
}

template <class T>
Volume copy_as(const Volume& source) {
    Volume out(source.geometry(), dtype_of<T>());
    const auto from = source.view().samples<std::uint8_t>();
    const auto to = out.samples<T>();
    for (std::size_t i = 0; i < from.size(); ++i) to[i] = T(from[i]);
    return out;
}

// The same values stored as uint8, int16, float32 and float64 give the same
// mesh bit for bit: samples are compared and interpolated in double.
TEST(MarchingCubes, SampleTypeDoesNotChangeTheMesh) {
    const GeneratedVolume g = generate_volume("gen:random:24:seed=3");
    Volume bytes(g.volume.geometry(), DType::UInt8);
    const auto u = g.volume.view().samples<float>();
    const auto b = bytes.samples<std::uint8_t>();
    for (std::size_t i = 0; i < u.size(); ++i)
        b[i] = std::uint8_t(std::floor(u[i] * 256.0f));
    for (double iso : {127.5, 128.0}) {
        SCOPED_TRACE("iso " + std::to_string(iso));
        const MarchingCubesParams params{.isovalue = iso};
        const IndexedMesh reference = marching_cubes(bytes.view(), params).mesh;
        ASSERT_GT(reference.triangles.size(), 0u);
        EXPECT_TRUE(
            marching_cubes(copy_as<std::int16_t>(bytes).view(), params).mesh ==
            reference);
        EXPECT_TRUE(marching_cubes(copy_as<float>(bytes).view(), params).mesh ==
                    reference);
        EXPECT_TRUE(
            marching_cubes(copy_as<double>(bytes).view(), params).mesh ==
            reference);
    }
}

// Integer samples equal to an integer iso are positive; their cut edges put
// the vertex exactly on the sample (t = 0), still one vertex per cut edge.
TEST(MarchingCubes, SamplesEqualToIsoArePositiveAndCarryTheirVertices) {
    const GeneratedVolume g = generate_volume("gen:random:16:seed=11");
    Volume levels(g.volume.geometry(), DType::UInt8);
    const auto u = g.volume.view().samples<float>();
    const auto b = levels.samples<std::uint8_t>();
    for (std::size_t i = 0; i < u.size(); ++i)
        b[i] = std::uint8_t(std::floor(u[i] * 4.0f));  // 0..3
    const double iso = 2.0;
    const MarchingCubesResult r =
        marching_cubes(levels.view(), {.isovalue = iso});
    ASSERT_GT(r.mesh.triangles.size(), 0u);
    expect_vertices_on_cut_edges(levels.view(), iso, r.mesh);
    EXPECT_TRUE(test::is_two_manifold(r.mesh)) << test::describe(r.mesh);
}

TEST(MarchingCubes, IsovalueOutsideTheDataRangeGivesAnEmptyMesh) {
    const GeneratedVolume g = generate_volume("gen:sphere:16");
    for (double iso : {-10.0, 10.0}) {
        const MarchingCubesResult r =
            marching_cubes(g.volume.view(), {.isovalue = iso});
        EXPECT_TRUE(r.mesh.points_world.empty());
        EXPECT_TRUE(r.mesh.triangles.empty());
        EXPECT_EQ(r.stats.active_cells, 0u);
        EXPECT_EQ(r.stats.vertices, 0u);
        EXPECT_EQ(r.stats.triangles, 0u);
    }
}

TEST(MarchingCubes, VolumeWithoutCellsGivesAnEmptyMesh) {
    VolumeGeometry geometry;
    geometry.dims = Eigen::Vector3i(1, 6, 6);
    Volume v(geometry, DType::Float32);
    v.samples<float>()[v.view().index(0, 2, 2)] = 1.0f;  // cut y/z edges
    const MarchingCubesResult r = marching_cubes(v.view(), {.isovalue = 0.5});
    EXPECT_TRUE(r.mesh.points_world.empty());
    EXPECT_TRUE(r.mesh.triangles.empty());
    EXPECT_EQ(r.stats.vertices, 0u);
}

TEST(MarchingCubes, InvalidInputThrows) {
    const GeneratedVolume g = generate_volume("gen:sphere:8");
    EXPECT_THROW(
        marching_cubes(g.volume.view(),
                       {.isovalue = std::numeric_limits<double>::quiet_NaN()}),
        InvalidInput);
    EXPECT_THROW(
        marching_cubes(g.volume.view(),
                       {.isovalue = std::numeric_limits<double>::infinity()}),
        InvalidInput);
    VolumeView no_data = g.volume.view();
    no_data.data = nullptr;
    EXPECT_THROW(marching_cubes(no_data), InvalidInput);
    VolumeView bad_spacing = g.volume.view();
    bad_spacing.geometry.spacing_world.x() = 0.0;
    EXPECT_THROW(marching_cubes(bad_spacing), InvalidInput);
}

}  // namespace
}  // namespace isoray
