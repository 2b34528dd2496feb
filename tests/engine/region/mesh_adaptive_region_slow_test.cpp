// Adaptive regions on whole grids (slow: minutes under the sanitizers'
// debug builds; mesh_adaptive_region_test.cpp has the small cases). The
// adaptive mesh made brick by brick. Oracles:
// - the uniform region mesh (tolerance 0 makes no coarse leaf);
// - one collapse of the whole grid's fine mesh onto the forest of every
//   brick's leaves (phase 2 over a single copy), against the bricks
//   meshed each from its own copy;
// - partitions into random boxes, stitched;
// - the uniform mesh's topology, the trilinear field at the vertices
//   (evaluated here), and independent two-sided distances, also with a
//   tolerance that changes from brick to brick (rings of detail).

#include "engine/region/mesh_adaptive_region.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <array>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "engine/exceptions.h"
#include "engine/io/read_volume.h"
#include "engine/volume/generate_volume.h"
#include "tests/support/adaptive_checks.h"
#include "tests/support/adaptive_region_checks.h"
#include "tests/support/adaptive_region_params.h"
#include "tests/support/crossing_checks.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/mesh_distance.h"
#include "tests/support/region_checks.h"
#include "tests/support/volume_helpers.h"
#include "tests/support/written_mesh_checks.h"

namespace isoray {
namespace {

using test::canonical;
using test::Input;
using test::params_for;
using test::describe;

// Analytic, smooth random, tie (quantised: samples at iso) and real
// volumes, in bricks small enough that every volume has several.
std::vector<Input> inputs() {
    std::vector<Input> in;
    for (const auto& [spec, brick] : std::vector<std::pair<std::string, int>>{
             {"gen:sphere:40", 16}, {"gen:torus:36", 8}, {"gen:gyroid:48", 16}}) {
        GeneratedVolume g = generate_volume(spec);
        in.push_back({spec, std::move(g.volume), g.default_isovalue, brick});
    }
    in.push_back({"upsampled random", test::upsampled_random(6, 6, 5), 0.5, 8});
    GeneratedVolume q = generate_volume("gen:random:12:seed=3:levels=4:border=1");
    in.push_back({"quantised random", std::move(q.volume), 0.5, 8, false});
    // A sphere's radius rounded to quarter voxels: samples at the isovalue
    // on coarse flat regions.
    VolumeGeometry geo;
    geo.dims = Eigen::Vector3i::Constant(33);
    Volume sphere(geo, DType::Float64);
    for (int k = 0; k < 33; ++k)
        for (int j = 0; j < 33; ++j)
            for (int i = 0; i < 33; ++i)
                sphere.samples<double>()[sphere.view().index(i, j, k)] =
                    std::round(4 * Eigen::Vector3d(i - 16, j - 16, k - 16).norm()) / 4;
    in.push_back({"quantised sphere", std::move(sphere), 11, 8});
    LoadedVolume nut = read_volume(std::string(ISORAY_SHARED_DATA_DIR) + "/nut.nhdr");
    const ValueRange r = value_range(nut.volume.view());
    in.push_back({"nut", std::move(nut.volume), 0.5 * (r.min + r.max), 16});
    return in;
}

// mesh_adaptive_region_test.cpp's small grids at full size: a 20³ sphere
// (three bricks a side) and the quantised random field.
TEST(AdaptiveRegion, SmallGridsMatchTheUniformMeshTheForestAndTheirPartitionsAtFullSize) {
    std::mt19937 rng(1221);
    test::expect_grids_match_the_uniform_mesh_the_forest_and_their_partitions(
        test::sphere_and_quantised_random(20), rng);
}

TEST(AdaptiveRegion, ZeroToleranceIsTheUniformRegionMesh) {
    for (const Input& in : inputs()) {
        SCOPED_TRACE(in.name);
        const VolumeSource source(in.volume.view());
        for (bool close : {false, true})
            for (bool embedded : {true, false}) {
                const AdaptiveRegionParams p =
                    params_for(in, 0.0, close, embedded, FaceKind::Quads);
                SCOPED_TRACE(describe(p));
                const CellBox grid = cell_grid(in.volume.view().geometry, close);
                const RegionMesh a = mesh_region(source, grid, p);
                const RegionMesh u = mesh_region(
                    source, grid,
                    DualContourParams{.isovalue = in.iso, .faces = FaceKind::Quads,
                                      .close_boundary = close, .embedded = embedded});
                EXPECT_GT(u.mesh.quads.size(), 0u);
                EXPECT_TRUE(canonical(a) == canonical(u));
                if (HasFailure()) return;
            }
    }
}

TEST(AdaptiveRegion, BricksMeshedApartAreOneCollapseOverTheForest) {
    for (const Input& in : inputs()) {
        SCOPED_TRACE(in.name);
        const VolumeSource source(in.volume.view());
        for (bool close : {false, true})
            for (bool embedded : {true, false}) {
                const double tol = embedded == close ? 0.5 : 2.0;
                const AdaptiveRegionParams p = params_for(in, tol, close, embedded);
                SCOPED_TRACE(describe(p));
                const CellBox grid = cell_grid(in.volume.view().geometry, close);
                const std::vector<BrickLeaf> forest = test::forest_of(source, grid, p);
                const RegionMesh bricks = mesh_region(source, grid, p);
                const RegionMesh whole =
                    detail::collapse_region(source, grid, grid, forest, p, std::nullopt);
                if (in.coarsens) {
                    EXPECT_GT(forest.size(), 0u);
                }
                EXPECT_TRUE(canonical(bricks) == canonical(whole));
                EXPECT_EQ(bricks.stats.broken_leaves, 0u);
                if (HasFailure()) return;
                }
    }
}

TEST(AdaptiveRegion, RandomPartitionsStitchToTheWholeMesh) {
    std::mt19937 rng(20261221);
    std::size_t regions = 0;
    for (const Input& in : inputs()) {
        SCOPED_TRACE(in.name);
        const VolumeSource source(in.volume.view());
        for (bool close : {false, true}) {
            const AdaptiveRegionParams p = params_for(in, 1.0, close, close);
            SCOPED_TRACE(describe(p));
            const CellBox grid = cell_grid(in.volume.view().geometry, close);
            const auto expected = canonical(mesh_region(source, grid, p));
            const std::vector<CellBox> boxes = test::random_partition(grid, 2, rng);
            std::vector<RegionMesh> parts;
            for (const CellBox& b : boxes) parts.push_back(mesh_region(source, b, p));
            regions += parts.size();
            EXPECT_TRUE(canonical(stitch_regions(parts)) == expected) << boxes.size() << " boxes";
            if (HasFailure()) return;
        }
    }
    EXPECT_GT(regions, 30u);
}

// Every vertex is on the finest trilinear surface (within 1e-9 voxels of
// it, by the field's value and gradient there) or is a vertex of the
// uniform mesh `u`: coarsening adds no vertex off the surface. (The
// uniform embedded mesh has a few, near the box's corners on open
// gyroids: a uniform mesher's matter.)
void expect_vertices_on_surface(const VolumeView& v, double iso, bool close,
                                const IndexedMesh& m, const IndexedMesh& u) {
    const Volume padded = test::padded(v, value_range(v).min);
    const VolumeView& f = close ? padded.view() : v;
    std::set<std::array<double, 3>> fine;
    for (const Eigen::Vector3d& p : u.points_world) fine.insert({p.x(), p.y(), p.z()});
    std::size_t off = 0;
    double worst = 0;
    for (const Eigen::Vector3d& p : m.points_world) {
        const double d = test::voxel_distance_to_surface(f, iso, p);
        if (d <= 1e-9 || fine.count({p.x(), p.y(), p.z()})) continue;
        ++off;
        worst = std::max(worst, d);
    }
    EXPECT_EQ(off, 0u) << "of " << m.points_world.size() << " vertices; worst " << worst;
}

TEST(AdaptiveRegion, SameTopologyAsTheUniformMeshAndWithinTolerance) {
    for (const Input& in : inputs()) {
        SCOPED_TRACE(in.name);
        const VolumeView v = in.volume.view();
        const VolumeSource source(v);
        for (bool close : {false, true})
            for (bool embedded : {true, false}) {
                const double tol = 1.0;
                const AdaptiveRegionParams p = params_for(in, tol, close, embedded);
                SCOPED_TRACE(describe(p));
                const IndexedMesh a =
                    mesh_region(source, cell_grid(v.geometry, close), p).mesh;
                const IndexedMesh u =
                    dual_contour(v, {.isovalue = in.iso, .close_boundary = close,
                                     .embedded = embedded})
                        .mesh;
                EXPECT_EQ(test::is_closed(a), test::is_closed(u));
                EXPECT_TRUE(test::is_two_manifold(a)) << test::describe(a);
                EXPECT_EQ(test::duplicate_face_count(a), 0u);
                EXPECT_EQ(test::euler_characteristic(a), test::euler_characteristic(u));
                EXPECT_EQ(test::connected_components(a), test::connected_components(u));
                EXPECT_EQ(a.triangles.size() < u.triangles.size(), in.coarsens);
                expect_vertices_on_surface(v, in.iso, close, a, u);
                const test::TwoSided d = test::two_sided_distance(v, in.iso, close, u, a);
                EXPECT_LE(d.fine_to_adaptive, tol);
                EXPECT_LE(d.adaptive_to_surface, tol);
                if (HasFailure()) return;
            }
    }
}

// A terrain-like field, sampled from its formula by a FieldSource: ground
// at height h(x, y) with hills, and a cave of radius 0.25 under it.
VolumeGeometry terrain_geometry() {
    VolumeGeometry geo;
    geo.dims = {49, 41, 33};
    geo.origin_world = {-1.5, -1.25, -1.0};
    geo.spacing_world = Eigen::Vector3d::Constant(1.0 / 16);
    return geo;
}

double terrain(const Eigen::Vector3d& p) {
    const double h = 0.2 * std::sin(2.1 * p.x()) * std::cos(1.7 * p.y()) +
                     0.08 * std::sin(5.3 * p.x() + 1.1 * p.y());
    const double ground = h - p.z();  // positive below the ground
    const double cave = (p - Eigen::Vector3d(0.3, -0.2, -0.45)).norm() - 0.25;
    return std::min(ground, cave);
}

// Rings of detail around a camera at cell `eye`: tolerance 0.25 in the
// bricks nearest it, then 1, then 4 (the brick's distance to it, cells).
std::function<double(const CellBox&)> rings(const Eigen::Vector3d& eye, double r1, double r2) {
    return [=](const CellBox& b) {
        const Eigen::Vector3d c = 0.5 * (b.lo + b.hi).cast<double>();
        const double d = (c - eye).norm();
        return d < r1 ? 0.25 : d < r2 ? 1.0 : 4.0;
    };
}

// The largest brick tolerance within a leaf's reach (kBrickHalo cells) of
// a point p in cells.
double allowed(const CellBox& grid, int brick, const AdaptiveRegionParams& p,
               const Eigen::Vector3d& at) {
    const Eigen::Vector3i n = brick_count(grid, brick);
    double tol = 0;
    for (int z = 0; z < n.z(); ++z)
        for (int y = 0; y < n.y(); ++y)
            for (int x = 0; x < n.x(); ++x) {
                const CellBox b = brick_cells(grid, brick, {x, y, z});
                const Eigen::Vector3d lo = b.lo.cast<double>().array() - kBrickHalo;
                const Eigen::Vector3d hi = b.hi.cast<double>().array() + kBrickHalo;
                if ((at.array() >= lo.array()).all() && (at.array() <= hi.array()).all())
                    tol = std::max(tol, p.brick_tolerance(b));
            }
    return tol;
}

TEST(AdaptiveRegion, LodRingsMeetClosedWithTheUniformTopologyWithinTheLocalTolerance) {
    std::vector<Input> in;
    for (const char* spec : {"gen:sphere:48", "gen:torus:48", "gen:gyroid:48"}) {
        GeneratedVolume g = generate_volume(spec);
        in.push_back({spec, std::move(g.volume), g.default_isovalue, 8});
    }
    const FieldSource field(terrain_geometry(), terrain);
    in.push_back({"terrain", read_box(field, {Eigen::Vector3i::Zero(), terrain_geometry().dims}),
                  0.0, 8});
    for (const Input& x : in) {
        SCOPED_TRACE(x.name);
        const VolumeView v = x.volume.view();
        const VolumeSource volume(v);
        const SampleSource& source =
            x.name == "terrain" ? static_cast<const SampleSource&>(field) : volume;
        for (bool embedded : {true, false}) {
            AdaptiveRegionParams p = params_for(x, 0, true, embedded);
            const CellBox grid = cell_grid(v.geometry, true);
            p.brick_tolerance = rings(Eigen::Vector3d(4, 6, 10), 14, 26);
            SCOPED_TRACE(describe(p));
            const RegionMesh r = mesh_region(source, grid, p);
            const IndexedMesh& a = r.mesh;
            const IndexedMesh u =
                dual_contour(v, {.isovalue = x.iso, .close_boundary = true,
                                 .embedded = embedded})
                    .mesh;
            EXPECT_TRUE(test::is_closed(a));
            EXPECT_TRUE(test::is_two_manifold(a)) << test::describe(a);
            EXPECT_EQ(test::euler_characteristic(a), test::euler_characteristic(u));
            EXPECT_EQ(test::connected_components(a), test::connected_components(u));
            EXPECT_EQ(r.stats.broken_leaves, 0u);
            EXPECT_LT(a.triangles.size(), u.triangles.size());
            expect_vertices_on_surface(v, x.iso, true, a, u);
            // Both directions, each point against its local tolerance.
            const IndexedMesh uv = test::in_voxels(u, v), av = test::in_voxels(a, v);
            const test::MeshDistance to_a(av, 0.5), to_u(uv, 0.5);
            std::size_t over = 0, probes = 0;
            const auto check = [&](const Eigen::Vector3d& q, double d) {
                ++probes;
                over += d > allowed(grid, p.brick, p, q);
            };
            for (const auto& q : uv.points_world) check(q, to_a(q));
            for (const auto& q : test::edge_crossings(v, x.iso, true))
                check(q, to_a(q) - to_u(q));
            for (const auto& q : test::face_samples(av, 4)) check(q, to_u(q));
            EXPECT_EQ(over, 0u) << "of " << probes << " probes";
            if (HasFailure()) return;
        }
    }
}

// Folds and cone fits do not look across brick faces; on inputs whose
// whole-grid embedded adaptive mesh has no crossing faces, the bricks'
// files as written (float32 coordinates) have none either.
TEST(AdaptiveRegion, EmbeddedBricksWrittenAsFloat32HaveNoCrossingFaces) {
    const test::TempDir dir;
    std::vector<Input> in;
    GeneratedVolume t = generate_volume("gen:torus:64");
    in.push_back({"torus", std::move(t.volume), t.default_isovalue, 8});
    LoadedVolume nut = read_volume(std::string(ISORAY_SHARED_DATA_DIR) + "/nut.nhdr");
    const ValueRange r = value_range(nut.volume.view());
    in.push_back({"nut", std::move(nut.volume), 0.5 * (r.min + r.max), 8});
    for (const Input& x : in)
        for (double tol : {0.5, 2.0}) {
            SCOPED_TRACE(x.name + " tol " + std::to_string(tol));
            const VolumeSource source(x.volume.view());
            const AdaptiveRegionParams p = params_for(x, tol, true, true);
            const RegionMesh m = mesh_region(source, cell_grid(x.volume.view().geometry, true), p);
            EXPECT_EQ(test::crossing_pairs(test::as_written(m.mesh, dir)), 0u);
        }
}

}  // namespace
}  // namespace isoray
