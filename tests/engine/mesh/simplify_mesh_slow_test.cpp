// simplify_mesh on larger fields and real volumes (slow label): the
// properties of simplify_mesh_test.cpp where sizes are closer to use, and
// its tests on the sizes its fields had before they were made smaller.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <utility>

#include "engine/io/read_volume.h"
#include "tests/support/simplify_checks.h"

namespace isoray {
namespace {

using test::Case;
using test::generated;

std::vector<Case> fields() {
    std::vector<Case> c;
    c.push_back({"sphere64", generated("gen:sphere:64"), 0.0, false});
    c.push_back({"torus64", generated("gen:torus:64"), 0.0, false});
    c.push_back({"gyroid32 closed", generated("gen:gyroid:32"), 0.0, true});
    c.push_back({"marschner-lobb40", generated("gen:marschner-lobb:40"), 0.5, false});
    for (int seed = 1; seed <= 3; ++seed)
        c.push_back({"random 6 up 6 seed " + std::to_string(seed),
                     test::upsampled_random(6, 6, seed), 0.5, false});
    for (int seed = 1; seed <= 3; ++seed)
        c.push_back({"quantised random seed " + std::to_string(seed),
                     generated("gen:random:12:seed=" + std::to_string(seed) +
                               ":levels=4:border=1"),
                     0.5, false});
    return c;
}

Case real(const std::string& name, double iso) {
    const std::filesystem::path file =
        std::filesystem::path(ISORAY_SHARED_DATA_DIR) / (name + ".nhdr");
    return {name, read_volume(file.string()).volume, iso, true};
}

// One ctest entry per field, so that ctest -j spreads them.
class SimplifyMeshLarger : public ::testing::TestWithParam<int> {};

TEST_P(SimplifyMeshLarger, KeepTopologyAndStayWithinTheTolerance) {
    const Case c = std::move(fields()[std::size_t(GetParam())]);
    for (const double tol : {0.25, 1.0}) {
        SCOPED_TRACE(c.name + " tolerance " + std::to_string(tol));
        const test::Simplified s = test::simplify(c, tol);
        test::expect_topology_kept(s);
        test::expect_within_tolerance(c, s, tol);
        if (HasFailure()) return;
    }
}

INSTANTIATE_TEST_SUITE_P(Fields, SimplifyMeshLarger, ::testing::Range(0, 10));

// simplify_mesh_test.cpp's fields at the sizes they are smaller than
// there, under its tests.
std::vector<Case> unit_fields_at_full_size() {
    std::vector<Case> c;
    c.push_back({"gyroid16 (open on the box)", generated("gen:gyroid:16"), 0.0, false});
    c.push_back({"gyroid16 closed", generated("gen:gyroid:16"), 0.0, true});
    c.push_back({"quantised random", generated("gen:random:8:seed=2:levels=4:border=1"), 0.5,
                 false});
    return c;
}

class SimplifyMeshFieldsAtFullSize : public ::testing::TestWithParam<int> {
protected:
    Case field() const { return std::move(unit_fields_at_full_size()[std::size_t(GetParam())]); }
};

TEST_P(SimplifyMeshFieldsAtFullSize, KeepsTopologyClosednessAndManifoldnessWithoutCrossings) {
    test::expect_topology_kept_at_half_and_two(field());
}

TEST_P(SimplifyMeshFieldsAtFullSize, EveryVertexLiesOnTheTrilinearSurface) {
    test::expect_placed_vertices_on_the_trilinear_surface(field());
}

TEST_P(SimplifyMeshFieldsAtFullSize,
       LargestDistanceBothWaysIsBetweenHalfTheToleranceAndTheTolerance) {
    test::expect_within_tolerance_at_a_quarter_and_one(field());
}

INSTANTIATE_TEST_SUITE_P(Fields, SimplifyMeshFieldsAtFullSize, ::testing::Range(0, 3));

TEST(SimplifyMesh, BoundaryOnTheBoxKeepsEveryVertexOfALargerGyroid) {
    test::expect_boundary_on_the_box_kept({"gyroid", generated("gen:gyroid:24"), 0.0, false}, 2.0);
}

TEST(SimplifyMeshRealVolumes, NutKeepsTopologyAndStaysWithinTheTolerance) {
    const Case nut = real("nut", 127.5);
    for (const double tol : {0.5, 1.0}) {
        SCOPED_TRACE("nut tolerance " + std::to_string(tol));
        const test::Simplified s = test::simplify(nut, tol);
        test::expect_topology_kept(s);
        test::expect_within_tolerance(nut, s, tol);
    }
}

TEST(SimplifyMeshRealVolumes, BrainsmallKeepsTopologyAlsoAtAnIsovalueOfTies) {
    // 30 equals many samples exactly (ties), 30.5 none.
    for (const double iso : {30.5, 30.0}) {
        SCOPED_TRACE("brainsmall iso " + std::to_string(iso));
        test::expect_topology_kept(test::simplify(real("brainsmall", iso), 0.5));
    }
}

}  // namespace
}  // namespace isoray
