// Uniform dual contouring: closed 2-manifold meshes with the topology of the
// trilinear interpolant and every vertex exactly on it.

#include "engine/uniform/dual_contour.h"
#include "engine/uniform/detail/fine_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <vector>

#include "engine/volume/generate_volume.h"
#include "engine/io/read_volume.h"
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
    test::expect_exact_or_tie_perturbed(v, 0.0, r);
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
    test::expect_exact_or_tie_perturbed(v, 0.0, r);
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
        test::expect_exact_or_tie_perturbed(g.volume.view(), 0.5, r);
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
        test::expect_exact_or_tie_perturbed(g.volume.view(), 0.5, r);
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

// The smaller shared volumes, and the heart at an isovalue its samples
// take (ties); dual_contour_slow_test.cpp has the larger ones, brainsmall
// also at an isovalue of ties.
TEST(DualContour, RealVolumesAreCleanAndExact) {
    test::expect_real_volumes_clean_and_exact(
        {{"nut.nhdr", 127.5}, {"heart.nhdr", 100.5}, {"heart.nhdr", 100.0},
         {"water.nhdr", 0.05}, {"imide.nhdr", 0.25}});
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

// The word-wide sweep that finds active cells against a cell-by-cell count
// of mixed corner signs, and the 8³ block census against its definition:
// random samples of every type on rows that end inside, at and across
// 64-bit words (x extents 2, 63–66, 129), both boundary modes, every vertex
// in an active cell.
template <class T>
void check_active_cells(const Eigen::Vector3i& dims, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    Volume vol({.dims = dims}, dtype_of<T>());
    std::uniform_int_distribution<int> d(0, 20);
    for (T& x : vol.samples<T>()) x = T(d(rng));
    const VolumeView v = vol.view();
    double lowest = 1e300;
    for (const T x : vol.samples<T>()) lowest = std::min(lowest, double(x));
    // Samples equal to iso are positive; at iso = the minimum the padding
    // (the minimum) is positive too and nothing is active.
    for (const double iso : {10.0, lowest})
    for (const bool close : {false, true}) {
        const double outside = lowest;
        const long lo = close ? -1 : 0;
        const Eigen::Vector3i n = dims + Eigen::Vector3i::Constant(close ? 1 : -1);
        const auto positive = [&](long i, long j, long k) {
            const bool in = i >= 0 && j >= 0 && k >= 0 && i < dims.x() &&
                            j < dims.y() && k < dims.z();
            return (in ? v.value(int(i), int(j), int(k)) : outside) >= iso;
        };
        std::vector<char> active(std::size_t(n.prod()), 0);
        std::size_t cells = 0;
        for (long k = 0; k < n.z(); ++k)
            for (long j = 0; j < n.y(); ++j)
                for (long i = 0; i < n.x(); ++i) {
                    int pos = 0;
                    for (int q = 0; q < 8; ++q)
                        pos += positive(lo + i + (q & 1), lo + j + (q >> 1 & 1),
                                        lo + k + (q >> 2));
                    const bool a = pos != 0 && pos != 8;
                    active[std::size_t((k * n.y() + j) * n.x() + i)] = a;
                    cells += a;
                }
        std::size_t blocks = 0, cut_blocks = 0;
        for (long bz = 0; bz < n.z(); bz += 8)
            for (long by = 0; by < n.y(); by += 8)
                for (long bx = 0; bx < n.x(); bx += 8) {
                    ++blocks;
                    bool some = false, every = true;
                    for (long k = bz; k <= std::min<long>(bz + 8, n.z()); ++k)
                        for (long j = by; j <= std::min<long>(by + 8, n.y()); ++j)
                            for (long i = bx; i <= std::min<long>(bx + 8, n.x()); ++i) {
                                const bool p = positive(lo + i, lo + j, lo + k);
                                some |= p;
                                every &= p;
                            }
                    cut_blocks += some && !every;
                }
        const detail::FineMesh r = detail::dual_contour_with_cells(
            v, {.isovalue = iso, .close_boundary = close});
        // The recorded cells come with dual_contour's own mesh.
        EXPECT_TRUE(r.mesh == dual_contour(v, {.isovalue = iso, .close_boundary = close}).mesh);
        SCOPED_TRACE(testing::Message() << dims.transpose() << " close " << close
                                        << " iso " << iso);
        EXPECT_EQ(cells > 0, iso == 10.0);
        EXPECT_EQ(r.stats.active_cells, cells);
        EXPECT_EQ(r.stats.blocks, blocks);
        EXPECT_EQ(r.stats.active_blocks, cut_blocks);
        for (const std::int64_t c : r.vertex_cell) {
            if (c == detail::kNoCell) continue;
            ASSERT_TRUE(active[std::size_t(c)]) << c;
        }
    }
}

TEST(DualContour, ActiveCellsAndBlocksEqualACellByCellCount) {
    std::uint64_t seed = 1;
    for (const int nx : {2, 63, 64, 65, 66, 129}) {
        const Eigen::Vector3i dims(nx, 3 + nx % 5, 10);
        check_active_cells<std::uint8_t>(dims, seed++);
        check_active_cells<std::int16_t>(dims, seed++);
        check_active_cells<float>(dims, seed++);
        check_active_cells<double>(dims, seed++);
    }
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
