// Self-test of the independent topology oracle (tests/support) on fields
// whose topology is known by construction, before other suites rely on it.

#include "tests/support/trilinear_topology.h"

#include <gtest/gtest.h>

#include "engine/volume/generate_volume.h"

namespace isoray::test {
namespace {

TEST(TrilinearTopology, SphereIsOneSurfaceOfEulerTwo) {
    const GeneratedVolume g = generate_volume("gen:sphere:17");
    const auto t = stable_trilinear_topology(g.volume.view(), 0.0, 2);
    ASSERT_TRUE(t);
    EXPECT_EQ(t->positive_components, 1);
    EXPECT_EQ(t->negative_components, 1);
    EXPECT_EQ(t->surface_components(), 1);
    EXPECT_EQ(t->surface_euler(), 2);
}

TEST(TrilinearTopology, TorusHasEulerZero) {
    const GeneratedVolume g = generate_volume("gen:torus:33");
    const auto t = stable_trilinear_topology(g.volume.view(), 0.0, 2);
    ASSERT_TRUE(t);
    EXPECT_EQ(t->surface_components(), 1);
    EXPECT_EQ(t->surface_euler(), 0);
}

TEST(TrilinearTopology, SeparateSpheresAndHollowShellCountEverySurface) {
    // Two spheres 3 voxels apart: two surfaces, χ = 2 + 2.
    const GeneratedVolume two = generate_volume("gen:spheres:33:gap=3");
    const auto a = stable_trilinear_topology(two.volume.view(), 0.0, 2);
    ASSERT_TRUE(a);
    EXPECT_EQ(a->surface_components(), 2);
    EXPECT_EQ(a->surface_euler(), 4);

    // A shell 0.4 < ‖p‖ < 0.8 (field 0.2 − |‖p‖ − 0.6|): a ball with a
    // cavity, two sphere-like surfaces, χ = 4.
    Volume shell(VolumeGeometry{.dims = {21, 21, 21}}, DType::Float64);
    auto s = shell.samples<double>();
    for (int k = 0; k < 21; ++k)
        for (int j = 0; j < 21; ++j)
            for (int i = 0; i < 21; ++i) {
                const Eigen::Vector3d p(i / 10.0 - 1, j / 10.0 - 1, k / 10.0 - 1);
                s[shell.view().index(i, j, k)] = 0.2 - std::abs(p.norm() - 0.6);
            }
    const auto b = stable_trilinear_topology(shell.view(), 0.0, 2);
    ASSERT_TRUE(b);
    EXPECT_EQ(b->positive_components, 1);
    EXPECT_EQ(b->negative_components, 2);
    EXPECT_EQ(b->surface_components(), 2);
    EXPECT_EQ(b->surface_euler(), 4);
}

TEST(TrilinearTopology, SinglePositiveSampleIsOneSphere) {
    Volume v(VolumeGeometry{.dims = {3, 3, 3}}, DType::UInt8);
    v.samples<std::uint8_t>()[13] = 1;  // centre sample
    const DigitalTopology t = trilinear_topology(v.view(), 0.5, 4);
    EXPECT_EQ(t.surface_components(), 1);
    EXPECT_EQ(t.surface_euler(), 2);
}

TEST(TrilinearTopology, DiagonalPositivesJoinOnlyThroughTheTrilinearField) {
    // Two positive samples at opposite corners of one face, values 1, the
    // other two 0, iso 0.4: the face saddle value is (1·1 − 0·0)/2 = 0.5 ≥ iso,
    // so the trilinear surface joins them into one component. At iso 0.6
    // the saddle is below iso and they separate into two.
    Volume v(VolumeGeometry{.dims = {4, 4, 3}}, DType::Float64);
    auto s = v.samples<double>();
    s[v.view().index(1, 1, 1)] = 1;
    s[v.view().index(2, 2, 1)] = 1;
    const auto joined = stable_trilinear_topology(v.view(), 0.4, 4);
    ASSERT_TRUE(joined);
    EXPECT_EQ(joined->surface_components(), 1);
    const auto split = stable_trilinear_topology(v.view(), 0.6, 4);
    ASSERT_TRUE(split);
    EXPECT_EQ(split->surface_components(), 2);
}

}  // namespace
}  // namespace isoray::test
