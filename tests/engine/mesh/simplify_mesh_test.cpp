// simplify_mesh: the properties of its file comment, each against an
// independent oracle: distances by the test's own point–triangle distance
// and searches of the trilinear field (tests/support), topology by Euler
// characteristic and components, crossings by score_quality, on analytic,
// random and quantised (tie) fields small enough for the sanitizer jobs;
// simplify_mesh_slow_test.cpp runs larger ones and real volumes.

#include "engine/mesh/simplify_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <utility>

#include "engine/exceptions.h"
#include "tests/support/simplify_checks.h"
#include "tests/support/temp_dir.h"
#include "tests/support/written_mesh_checks.h"

namespace isoray {
namespace {

using test::Case;
using test::generated;
using test::Simplified;
using test::simplify;
using test::TempDir;

std::vector<Case> fields() {
    std::vector<Case> c;
    c.push_back({"sphere24", generated("gen:sphere:24"), 0.0, false});
    c.push_back({"torus24", generated("gen:torus:24"), 0.0, false});
    c.push_back({"gyroid16 (open on the box)", generated("gen:gyroid:16"), 0.0, false});
    c.push_back({"gyroid16 closed", generated("gen:gyroid:16"), 0.0, true});
    c.push_back({"random 5 up 4", test::upsampled_random(5, 4, 1), 0.5, false});
    c.push_back({"quantised random", generated("gen:random:8:seed=2:levels=4:border=1"), 0.5,
                 false});
    return c;
}

// One ctest entry per field, so that ctest -j spreads them (the
// sanitizer jobs run these at a tenth of the speed).
class SimplifyMeshFields : public ::testing::TestWithParam<int> {
protected:
    Case field() const { return std::move(fields()[std::size_t(GetParam())]); }
};

TEST_P(SimplifyMeshFields, KeepsTopologyClosednessAndManifoldnessWithoutCrossings) {
    const Case c = field();
    for (const double tol : {0.5, 2.0}) {
        SCOPED_TRACE(c.name + " tolerance " + std::to_string(tol));
        test::expect_topology_kept(simplify(c, tol));
        if (HasFailure()) return;
    }
}

TEST(SimplifyMesh, EveryVertexLiesOnTheTrilinearSurface) {
    for (const Case& c : fields()) {
        SCOPED_TRACE(c.name);
        const Simplified s = simplify(c, 1.0);
        EXPECT_GT(s.simplified.stats.placed_collapses, 0u);
        const Volume padded_ref = test::padded(c.volume.view(), value_range(c.volume.view()).min);
        const VolumeView ref = c.close ? padded_ref.view() : c.volume.view();
        // Kept vertices are the uniform mesh's own (exact or tie-perturbed
        // as dual_contour's tests check); placed ones are new roots.
        std::set<std::array<double, 3>> input;
        for (const auto& p : s.uniform.mesh.points_world) input.insert({p.x(), p.y(), p.z()});
        double worst = 0;
        std::size_t placed = 0;
        for (const auto& p : s.simplified.mesh.points_world) {
            if (input.count({p.x(), p.y(), p.z()})) continue;
            ++placed;
            worst = std::max(worst, test::voxel_distance_to_surface(ref, c.iso, p));
        }
        EXPECT_GT(placed, 0u);
        EXPECT_LE(worst, 1e-9);
    }
}

TEST_P(SimplifyMeshFields, LargestDistanceBothWaysIsBetweenHalfTheToleranceAndTheTolerance) {
    const Case c = field();
    for (const double tol : {0.25, 1.0}) {
        SCOPED_TRACE(c.name + " tolerance " + std::to_string(tol));
        test::expect_within_tolerance(c, simplify(c, tol), tol);
    }
}

INSTANTIATE_TEST_SUITE_P(Fields, SimplifyMeshFields, ::testing::Range(0, 6));

TEST(SimplifyMesh, ZeroToleranceGivesTheInputTriangles) {
    const Case c{"sphere24", generated("gen:sphere:24"), 0.0, false};
    const Simplified s = simplify(c, 0.0);
    EXPECT_EQ(s.simplified.mesh.points_world, s.uniform.mesh.points_world);
    EXPECT_EQ(s.simplified.mesh.triangles, s.uniform.mesh.triangles);
    EXPECT_EQ(s.simplified.stats.collapses, 0u);
}

TEST(SimplifyMesh, EmptyInputGivesAnEmptyMesh) {
    const Volume v = generated("gen:sphere:16");
    const SimplifyMeshResult r = simplify_mesh(v.view(), {}, {.isovalue = 10.0, .tolerance = 1});
    EXPECT_TRUE(r.mesh.points_world.empty());
    EXPECT_TRUE(r.mesh.triangles.empty());
}

TEST(SimplifyMesh, BadToleranceOrVertexIndexIsInvalidInput) {
    const Volume v = generated("gen:sphere:16");
    const IndexedMesh m = dual_contour(v.view(), {}).mesh;
    for (const double tol : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()})
        EXPECT_THROW(simplify_mesh(v.view(), m, {.tolerance = tol}), InvalidInput);
    IndexedMesh bad = m;
    bad.triangles.push_back({0, 1, std::uint32_t(m.points_world.size())});
    EXPECT_THROW(simplify_mesh(v.view(), bad, {.tolerance = 1}), InvalidInput);
}

TEST(SimplifyMesh, SameMeshBitForBitOnEveryRun) {
    const Case c{"random", test::upsampled_random(6, 6, 4), 0.5, false};
    const Simplified a = simplify(c, 1.0), b = simplify(c, 1.0);
    EXPECT_EQ(a.simplified.mesh, b.simplified.mesh);
}

TEST(SimplifyMesh, BoundaryOnTheBoxKeepsEveryVertex) {
    const Case c{"gyroid", generated("gen:gyroid:24"), 0.0, false};
    const Simplified s = simplify(c, 2.0);
    const auto boundary_points = [](const IndexedMesh& m) {
        std::set<std::array<double, 3>> out;
        for (const auto& [edge, use] : test::edge_uses(m))
            if (use.count == 1)
                for (const std::uint32_t v : {edge.first, edge.second}) {
                    const auto& p = m.points_world[v];
                    out.insert({p.x(), p.y(), p.z()});
                }
        return out;
    };
    const auto before = boundary_points(s.uniform.mesh);
    EXPECT_FALSE(before.empty());
    EXPECT_EQ(boundary_points(s.simplified.mesh), before);
}

TEST(SimplifyMesh, WrittenFileIsClosedManifoldAndNondegenerate) {
    const TempDir dir;
    const Case c{"torus", generated("gen:torus:40"), 0.0, false};
    const Simplified s = simplify(c, 1.0);
    const IndexedMesh read = test::as_written(s.simplified.mesh, dir);
    EXPECT_TRUE(test::is_closed(read));
    EXPECT_TRUE(test::is_two_manifold(read));
    EXPECT_EQ(test::euler_characteristic(read), 0);
    EXPECT_EQ(test::crossing_pairs(read), 0u);
}

}  // namespace
}  // namespace isoray
