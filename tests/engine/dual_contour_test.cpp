// Uniform dual contouring: closed 2-manifold meshes with the topology of the
// trilinear interpolant and every vertex exactly on it.

#include "engine/dual_contour.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "engine/generate_volume.h"
#include "engine/read_volume.h"
#include "octree/parallel.h"
#include "tests/support/cell_graph_topology.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/trilinear_topology.h"
#include "tests/support/volume_helpers.h"

namespace isoray {
namespace {

using std::numbers::pi;

void expect_clean(const IndexedMesh& m) {
    EXPECT_TRUE(test::is_two_manifold(m)) << test::describe(m);
    EXPECT_EQ(test::degenerate_face_count(m), 0u);
    EXPECT_EQ(test::duplicate_face_count(m), 0u);
    EXPECT_EQ(test::coincident_vertex_count(m), 0u);
}

void expect_clean_closed(const IndexedMesh& m) {
    EXPECT_TRUE(test::is_closed(m)) << test::describe(m);
    expect_clean(m);
}

double worst_vertex_distance(const VolumeView& v, double iso,
                             const IndexedMesh& m) {
    double worst = 0;
    for (const Eigen::Vector3d& p : m.points_world)
        worst = std::max(worst, test::voxel_distance_to_surface(v, iso, p));
    return worst;
}

// Vertices are exact (1e-9 voxel) except those the mesher placed on the
// tie-perturbed surface f = iso − ε (at most stats.tie_vertices of them),
// whose value residual is bounded by the largest ε used, 1e-6·max|T| of
// their cell (max|T| ≤ the value range).
void expect_exact_or_tie_perturbed(const VolumeView& v, double iso,
                                   const DualContourResult& r) {
    const ValueRange range = value_range(v);
    const double bound = 1e-6 * (range.max - range.min);
    std::size_t inexact = 0;
    for (const Eigen::Vector3d& p : r.mesh.points_world) {
        if (test::voxel_distance_to_surface(v, iso, p) <= 1e-9) continue;
        ++inexact;
        // Residual |f − iso| from the same independent evaluation.
        const double g = test::trilinear_value(v, p) - iso;
        EXPECT_LE(std::abs(g), bound) << p.transpose();
    }
    EXPECT_LE(inexact, r.stats.tie_vertices);
}

void expect_glued_as_classified(const VolumeView& v, double iso,
                                const IndexedMesh& m) {
    const test::CellGraphTopology ref = test::cell_graph_topology(v, iso);
    EXPECT_EQ(test::euler_characteristic(m), ref.euler);
    EXPECT_EQ(long(test::connected_components(m)), ref.components);
}

std::filesystem::path shared(const std::string& name) {
    return std::filesystem::path(ISORAY_SHARED_DATA_DIR) / name;
}

TEST(DualContour, SphereIsClosedWithAnalyticAreaAndExactVertices) {
    const GeneratedVolume g = generate_volume("gen:sphere:128");
    const VolumeView v = g.volume.view();
    const DualContourResult r = dual_contour(v, {.isovalue = 0});
    expect_clean_closed(r.mesh);
    EXPECT_EQ(test::euler_characteristic(r.mesh), 2);
    EXPECT_EQ(test::connected_components(r.mesh), 1u);
    const double radius = 0.8;
    EXPECT_NEAR(test::surface_area(r.mesh) / (4 * pi * radius * radius), 1.0,
                0.005);
    EXPECT_GT(test::signed_enclosed_volume(r.mesh), 0.0);  // normals outward
    EXPECT_LE(worst_vertex_distance(v, 0.0, r.mesh), 1e-9);
    EXPECT_EQ(r.stats.inconsistent_loops, 0u);
}

TEST(DualContour, TorusIsClosedWithAnalyticAreaAndExactVertices) {
    const GeneratedVolume g = generate_volume("gen:torus:128");
    const VolumeView v = g.volume.view();
    const DualContourResult r = dual_contour(v, {.isovalue = 0});
    expect_clean_closed(r.mesh);
    EXPECT_EQ(test::euler_characteristic(r.mesh), 0);
    EXPECT_EQ(test::connected_components(r.mesh), 1u);
    const double big = 0.6, small = 0.25;  // Pappus: A = 4π² R r
    EXPECT_NEAR(test::surface_area(r.mesh) / (4 * pi * pi * big * small), 1.0,
                0.005);
    EXPECT_LE(worst_vertex_distance(v, 0.0, r.mesh), 1e-9);
}

// Analytic fields closed by padding, against the independent lattice
// topology of the padded volume.
TEST(DualContour, AnalyticFieldsMatchIndependentLatticeTopology) {
    for (const char* spec : {"gen:gyroid:24", "gen:marschner-lobb:33",
                             "gen:tangle:28", "gen:spheres:32:gap=0.5",
                             "gen:torus:24"}) {
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        const VolumeView v = g.volume.view();
        const double iso = g.default_isovalue;
        const DualContourResult r =
            dual_contour(v, {.isovalue = iso, .close_boundary = true});
        expect_clean_closed(r.mesh);
        const Volume p = test::padded(v, value_range(v).min);
        const auto ref = test::stable_trilinear_topology(p.view(), iso, 4);
        ASSERT_TRUE(ref) << "lattice reference unstable";
        EXPECT_EQ(test::euler_characteristic(r.mesh), ref->surface_euler());
        EXPECT_EQ(long(test::connected_components(r.mesh)),
                  ref->surface_components());
        // Vertices of the padding layer lie in the padded volume's cells;
        // gyroid samples within rounding of iso at the box corners make
        // near-ties there.
        expect_exact_or_tie_perturbed(p.view(), iso, r);
    }
}

TEST(DualContour, RandomBorderedFieldsAreClosedManifoldsGluedAsClassified) {
    for (int seed = 1; seed <= 200; ++seed) {
        const int n = 4 + seed % 13;  // 4³ … 16³
        const std::string spec = "gen:random:" + std::to_string(n) +
                                 ":seed=" + std::to_string(seed) + ":border=1";
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        const DualContourResult r =
            dual_contour(g.volume.view(), {.isovalue = 0.5});
        expect_clean_closed(r.mesh);
        expect_glued_as_classified(g.volume.view(), 0.5, r.mesh);
        EXPECT_EQ(r.stats.inconsistent_loops, 0u);
        EXPECT_EQ(r.stats.attachment_fallbacks, 0u);
        EXPECT_LE(worst_vertex_distance(g.volume.view(), 0.5, r.mesh), 1e-9);
        if (HasFailure()) return;
    }
}

// The independent reference on random fields: dense trilinear up-sampling
// with digital topology (tests/support/trilinear_topology.h).
TEST(DualContour, RandomBorderedFieldsMatchIndependentLatticeTopology) {
    int escalated = 0;
    for (int seed = 1; seed <= 60; ++seed) {
        const int n = 4 + seed % 3;  // 4³ … 6³: up to 64 per cell stays cheap
        const std::string spec = "gen:random:" + std::to_string(n) +
                                 ":seed=" + std::to_string(seed) + ":border=1";
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        const DualContourResult r =
            dual_contour(g.volume.view(), {.isovalue = 0.5});
        const test::LatticeVerdict verdict = test::lattice_confirms(
            g.volume.view(), 0.5, long(test::connected_components(r.mesh)),
            test::euler_characteristic(r.mesh), 8, 64);
        EXPECT_TRUE(verdict.confirmed)
            << "lattice at s=" << verdict.resolution << ": "
            << verdict.topology.surface_components() << " components, chi "
            << verdict.topology.surface_euler() << "; mesh "
            << test::connected_components(r.mesh) << ", chi "
            << test::euler_characteristic(r.mesh);
        escalated += verdict.resolution > 16;
    }
    RecordProperty("escalated_beyond_16", escalated);
}

// Real volumes closed by padding, against the lattice reference.
TEST(DualContour, RealVolumesMatchIndependentLatticeTopology) {
    struct Case {
        const char* file;
        double iso;
    };
    for (const Case c : {Case{"nut.nhdr", 127.5}, Case{"heart.nhdr", 100.5},
                         Case{"water.nhdr", 0.05}, Case{"imide.nhdr", 0.25},
                         Case{"em_1c3w.nhdr", 0.09}}) {
        SCOPED_TRACE(c.file);
        if (!std::filesystem::exists(shared(c.file)))
            GTEST_SKIP() << "shared data not present";
        const LoadedVolume in = read_volume(shared(c.file).string());
        const VolumeView v = in.volume.view();
        const DualContourResult r =
            dual_contour(v, {.isovalue = c.iso, .close_boundary = true});
        const Volume p = test::padded(v, value_range(v).min);
        const test::LatticeVerdict verdict = test::lattice_confirms(
            p.view(), c.iso, long(test::connected_components(r.mesh)),
            test::euler_characteristic(r.mesh), 2, 8);
        EXPECT_TRUE(verdict.confirmed)
            << "lattice at s=" << verdict.resolution << ": "
            << verdict.topology.surface_components() << " components, chi "
            << verdict.topology.surface_euler() << "; mesh "
            << test::connected_components(r.mesh) << ", chi "
            << test::euler_characteristic(r.mesh);
    }
}

TEST(DualContour, DiagonalPlacementGivesTheSameTopology) {
    for (int seed = 1; seed <= 60; ++seed) {
        const int n = 4 + seed % 9;
        const std::string spec = "gen:random:" + std::to_string(n) +
                                 ":seed=" + std::to_string(seed) + ":border=1";
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        const DualContourResult r = dual_contour(
            g.volume.view(),
            {.isovalue = 0.5, .placement = PlacementMode::Diagonal});
        expect_clean_closed(r.mesh);
        expect_glued_as_classified(g.volume.view(), 0.5, r.mesh);
        EXPECT_LE(worst_vertex_distance(g.volume.view(), 0.5, r.mesh), 1e-9);
        if (HasFailure()) return;
    }
}

// Isovalue equal to many sample values: values are multiples of 1/L.
TEST(DualContour, TiesAtSampleValuesStayClosedCleanManifolds) {
    for (int seed = 1; seed <= 120; ++seed) {
        const int n = 4 + seed % 10;
        const int levels = seed % 2 ? 4 : 8;
        const std::string spec = "gen:random:" + std::to_string(n) + ":seed=" +
                                 std::to_string(seed) + ":border=1:levels=" +
                                 std::to_string(levels);
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        for (PlacementMode mode :
             {PlacementMode::Projected, PlacementMode::Diagonal}) {
            const DualContourResult r = dual_contour(
                g.volume.view(), {.isovalue = 0.5, .placement = mode});
            expect_clean_closed(r.mesh);
            expect_glued_as_classified(g.volume.view(), 0.5, r.mesh);
            EXPECT_EQ(r.stats.attachment_fallbacks, 0u);
            expect_exact_or_tie_perturbed(g.volume.view(), 0.5, r);
        }
        if (HasFailure()) return;
    }
}

TEST(DualContour, OpenSurfacesEndOnTheBoxWithCleanBoundaryLoops) {
    for (int seed = 1; seed <= 40; ++seed) {
        const int n = 4 + seed % 9;
        const std::string spec =
            "gen:random:" + std::to_string(n) + ":seed=" + std::to_string(seed);
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        const VolumeView v = g.volume.view();
        const DualContourResult r = dual_contour(v, {.isovalue = 0.5});
        expect_clean(r.mesh);
        expect_glued_as_classified(v, 0.5, r.mesh);
        // Every boundary edge runs on the box between two box crossings.
        const auto on_box = [&](const Eigen::Vector3d& p) {
            for (int a = 0; a < 3; ++a)
                if (p[a] == -1.0 || p[a] == 1.0) return true;
            return false;
        };
        for (const auto& [edge, use] : test::edge_uses(r.mesh)) {
            if (use.count != 1) continue;
            EXPECT_TRUE(on_box(r.mesh.points_world[edge.first]) &&
                        on_box(r.mesh.points_world[edge.second]));
        }
        EXPECT_EQ(test::boundary_edge_count(r.mesh) > 0,
                  r.stats.boundary_vertices > 0);
        // Closing the box instead gives a closed mesh.
        const DualContourResult c =
            dual_contour(v, {.isovalue = 0.5, .close_boundary = true});
        expect_clean_closed(c.mesh);
        if (HasFailure()) return;
    }
}

TEST(DualContour, RealVolumesAreCleanAndExact) {
    struct Case {
        const char* file;
        double iso;
    };
    for (const Case c : {Case{"nut.nhdr", 127.5}, Case{"em_1c3w.nhdr", 0.09},
                         Case{"heart.nhdr", 100.5}, Case{"water.nhdr", 0.05},
                         Case{"imide.nhdr", 0.25}, Case{"dx_mri.nhdr", 10500.5},
                         Case{"brainsmall.nhdr", 30.5},
                         Case{"brainsmall.nhdr", 30.0}}) {
        SCOPED_TRACE(std::string(c.file) + " iso " + std::to_string(c.iso));
        if (!std::filesystem::exists(shared(c.file)))
            GTEST_SKIP() << "shared data not present";
        const LoadedVolume in = read_volume(shared(c.file).string());
        const VolumeView v = in.volume.view();
        const DualContourResult open = dual_contour(v, {.isovalue = c.iso});
        expect_clean(open.mesh);
        EXPECT_EQ(open.stats.attachment_fallbacks, 0u);
        expect_exact_or_tie_perturbed(v, c.iso, open);
        const DualContourResult closed =
            dual_contour(v, {.isovalue = c.iso, .close_boundary = true});
        expect_clean_closed(closed.mesh);
        const Volume p = test::padded(v, value_range(v).min);
        expect_exact_or_tie_perturbed(p.view(), c.iso, closed);
        if (HasFailure()) return;
    }
}

TEST(DualContour, NutIsOneClosedGenusOneSurface) {
    if (!std::filesystem::exists(shared("nut.nhdr")))
        GTEST_SKIP() << "shared data not present";
    const LoadedVolume in = read_volume(shared("nut.nhdr").string());
    const DualContourResult r =
        dual_contour(in.volume.view(), {.isovalue = 127.5});
    expect_clean_closed(r.mesh);
    EXPECT_EQ(test::euler_characteristic(r.mesh), 0);
    EXPECT_EQ(test::connected_components(r.mesh), 1u);
}

TEST(DualContour, OutputIsBitIdenticalForAnyThreadCount) {
    const GeneratedVolume g = generate_volume("gen:gyroid:40");
    const DualContourResult seq = dual_contour(
        g.volume.view(),
        {.isovalue = 0, .policy = ExecutionPolicy::Sequential});
    IndexedMesh one, two;
    {
        ThreadLimit limit(1);
        one = dual_contour(g.volume.view(), {.isovalue = 0}).mesh;
    }
    {
        ThreadLimit limit(2);
        two = dual_contour(g.volume.view(), {.isovalue = 0}).mesh;
    }
    EXPECT_TRUE(seq.mesh == one);
    EXPECT_TRUE(seq.mesh == two);
    EXPECT_GT(seq.mesh.triangles.size(), 1000u);
}

TEST(DualContour, QuadModeKeepsQuadsAndTheSameSurface) {
    const GeneratedVolume g = generate_volume("gen:gyroid:24");
    const DualContourResult t = dual_contour(g.volume.view(), {.isovalue = 0});
    const DualContourResult q = dual_contour(
        g.volume.view(), {.isovalue = 0, .faces = FaceKind::Quads});
    expect_clean(q.mesh);
    EXPECT_GT(q.mesh.quads.size(), 0u);
    EXPECT_EQ(t.mesh.points_world, q.mesh.points_world);
    EXPECT_EQ(t.mesh.triangles.size(),
              q.mesh.triangles.size() + 2 * q.mesh.quads.size());
    EXPECT_EQ(test::euler_characteristic(t.mesh),
              test::euler_characteristic(q.mesh));
}

TEST(DualContour, BadInputIsRejected) {
    Volume flat(VolumeGeometry{.dims = {5, 5, 1}}, DType::Float32);
    EXPECT_THROW(dual_contour(flat.view(), {.isovalue = 0}), InvalidInput);
    const GeneratedVolume g = generate_volume("gen:sphere:8");
    EXPECT_THROW(dual_contour(g.volume.view(), {.isovalue = std::nan("")}),
                 InvalidInput);
    EXPECT_EQ(dual_contour(g.volume.view(), {.isovalue = 10}).mesh.face_count(),
              0u);
}

}  // namespace
}  // namespace isoray
