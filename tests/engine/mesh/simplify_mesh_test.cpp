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

// The gyroids and the quantised field are smaller than in the slow suite,
// which runs these tests on the 16³ gyroids and an 8³ quantised field.
std::vector<Case> fields() {
    std::vector<Case> c;
    c.push_back({"sphere24", generated("gen:sphere:24"), 0.0, false});
    c.push_back({"torus24", generated("gen:torus:24"), 0.0, false});
    c.push_back({"gyroid12 (open on the box)", generated("gen:gyroid:12"), 0.0, false});
    c.push_back({"gyroid12 closed", generated("gen:gyroid:12"), 0.0, true});
    c.push_back({"random 5 up 4", test::upsampled_random(5, 4, 1), 0.5, false});
    c.push_back({"quantised random", generated("gen:random:7:seed=2:levels=4:border=1"), 0.5,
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
    test::expect_topology_kept_at_half_and_two(field());
}

TEST(SimplifyMesh, EveryVertexLiesOnTheTrilinearSurface) {
    for (const Case& c : fields()) test::expect_placed_vertices_on_the_trilinear_surface(c);
}

TEST_P(SimplifyMeshFields, LargestDistanceBothWaysIsBetweenHalfTheToleranceAndTheTolerance) {
    test::expect_within_tolerance_at_a_quarter_and_one(field());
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

// A 16³ gyroid at tolerance 2 (simplify_mesh_slow_test.cpp: 24³).
TEST(SimplifyMesh, BoundaryOnTheBoxKeepsEveryVertex) {
    test::expect_boundary_on_the_box_kept({"gyroid", generated("gen:gyroid:16"), 0.0, false}, 2.0);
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
