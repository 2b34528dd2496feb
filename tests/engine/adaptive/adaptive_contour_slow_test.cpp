// The adaptive mesher's acceptance table: for sphere, torus, Marschner–Lobb,
// nut and brainsmall at tolerances 0.1, 0.25, 0.5 and 1 voxel, the mesh is
// clean with the uniform mesh's topology and its two-sided distance to the
// fine surface stays within the tolerance (exact surface points — uniform
// vertices and grid-edge crossings — to the mesh; 15 samples per adaptive
// triangle to the uniform mesh). Prints triangles(adaptive) /
// triangles(uniform) and the measured distances.

#include <algorithm>
#include <gtest/gtest.h>

#include <cctype>
#include <cstdio>
#include <string>

#include "engine/adaptive/adaptive_contour.h"
#include "engine/volume/generate_volume.h"
#include "engine/io/read_volume.h"
#include "tests/support/adaptive_checks.h"
#include "tests/support/dual_checks.h"
#include "tests/support/mesh_checks.h"

namespace isoray {
namespace {

// The unit suite's topology tests at full size: analytic fields at three
// tolerances, open and closed; 24 up-sampled random fields, raw noise and
// tie fields.
using test::expect_same_topology_as_uniform;

TEST(AdaptiveContourTopology, AnalyticFieldsAtFullSize) {
    for (const char* spec : {"gen:sphere:64", "gen:torus:64",
                             "gen:marschner-lobb:41", "gen:gyroid:40",
                             "gen:tangle:40", "gen:spheres:48"}) {
        const GeneratedVolume g = generate_volume(spec);
        for (double tol : {0.1, 0.5, 2.0})
            for (bool close : {false, true}) {
                SCOPED_TRACE(std::string(spec) + " tol " + std::to_string(tol) +
                             (close ? " closed" : " open"));
                expect_same_topology_as_uniform(g.volume.view(),
                                                g.default_isovalue, tol, close);
                if (HasFailure()) return;
            }
    }
}

TEST(AdaptiveContourTopology, TwentyFourRandomFields) {
    for (int seed = 1; seed <= 24; ++seed) {
        SCOPED_TRACE(seed);
        const Volume smooth =
            test::upsampled_random(5 + seed % 4, 2 + seed % 4, seed);
        for (double tol : {0.25, 1.0, 4.0})
            for (bool close : {false, true})
                expect_same_topology_as_uniform(smooth.view(), 0.5, tol, close);
        const std::string n = std::to_string(6 + seed % 9);
        const GeneratedVolume raw = generate_volume(
            "gen:random:" + n + ":seed=" + std::to_string(seed));
        expect_same_topology_as_uniform(raw.volume.view(), 0.5, 1.0, true);
        const GeneratedVolume ties = generate_volume(
            "gen:random:" + n + ":seed=" + std::to_string(seed) +
            ":levels=4:border=1");
        expect_same_topology_as_uniform(ties.volume.view(), 0.5, 1.0, false);
        if (HasFailure()) return;
    }
}

// A sphere of radius 38 voxels is flat enough for a 4× reduction at 1
// (adaptive_contour_test.cpp has the 19-voxel one).
TEST(AdaptiveContour, FewerTrianglesAsToleranceGrowsOnALargerSphere) {
    const GeneratedVolume g = generate_volume("gen:sphere:96");
    test::expect_fewer_triangles_as_tolerance_grows(g.volume.view(), 0.0);
}

// One test per volume so ctest spreads the table over the cores.
class AdaptiveContourTable : public ::testing::TestWithParam<const char*> {};

// The tolerance means what it says: the largest two-sided distance the
// coarse leaves add lies between half the tolerance and the tolerance.
TEST_P(AdaptiveContourTable, CleanWithUniformTopologyAndLargestDistanceNearTheTolerance) {
    std::string spec = GetParam();
    if (spec.rfind("gen:", 0) != 0) spec = test::shared(spec).string();
    const LoadedVolume lv = read_volume(spec, {});
    const VolumeView v = lv.volume.view();
    const double iso = lv.suggested_isovalue ? *lv.suggested_isovalue
                       : spec == "gen:marschner-lobb:64" ? 0.5
                                                         : 0.0;
    // The uniform mesh the adaptive one coarsens (both embedded).
    const IndexedMesh u =
        dual_contour(v, {.isovalue = iso, .close_boundary = true}).mesh;
    std::printf("| volume | tol | triangles | ratio | fine→adaptive (excess) | "
                "adaptive→fine | adaptive→surface | uniform deviation |\n");
    for (double tol : {0.1, 0.25, 0.5, 1.0}) {
        SCOPED_TRACE(spec + " tol " + std::to_string(tol));
        const AdaptiveContourResult a = adaptive_contour(
            v, {.isovalue = iso, .tolerance = tol, .close_boundary = true});
        test::expect_clean_closed(a.mesh);
        EXPECT_EQ(test::euler_characteristic(a.mesh),
                  test::euler_characteristic(u));
        EXPECT_EQ(test::connected_components(a.mesh),
                  test::connected_components(u));
        EXPECT_EQ(a.stats.pinched_faces, 0u);
        const test::TwoSided d =
            test::two_sided_distance(v, iso, true, u, a.mesh);
        EXPECT_LE(d.fine_to_adaptive, tol);
        EXPECT_LE(d.adaptive_to_surface, tol);
        EXPECT_GE(std::max(d.fine_to_adaptive, d.adaptive_to_surface), 0.5 * tol);
        std::printf("| %s | %.2f | %zu | %.3f | %.3f | %.3f | %.3f | %.3f |\n",
                    lv.source.c_str(), tol, a.mesh.triangles.size(),
                    double(a.mesh.triangles.size()) /
                        double(u.triangles.size()),
                    d.fine_to_adaptive, d.adaptive_to_fine,
                    d.adaptive_to_surface, d.uniform_deviation);
    }
}

INSTANTIATE_TEST_SUITE_P(FiveVolumes, AdaptiveContourTable,
                         ::testing::Values("gen:sphere:128", "gen:torus:128",
                                           "gen:marschner-lobb:64", "nut.nhdr",
                                           "brainsmall.nhdr"),
                         [](const auto& info) {
                             std::string n;
                             for (const char* c = info.param; *c && *c != '.'; ++c)
                                 if (std::isalnum(static_cast<unsigned char>(*c)))
                                     n += *c;
                             return n.substr(n.rfind("gen", 0) == 0 ? 3 : 0);
                         });

}  // namespace
}  // namespace isoray
