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
#include "tests/support/dual_checks.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/trilinear_topology.h"
#include "tests/support/volume_helpers.h"

namespace isoray {
namespace {

using std::numbers::pi;

using test::expect_clean;
using test::expect_clean_closed;
using test::expect_exact_or_tie_perturbed;
using test::expect_glued_as_classified;
using test::shared;
using test::worst_vertex_distance;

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
