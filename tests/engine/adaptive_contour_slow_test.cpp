// The adaptive mesher's acceptance table: for sphere, torus, Marschner–Lobb,
// nut and brainsmall at tolerances 0.1, 0.25, 0.5 and 1 voxel, the mesh is
// clean with the uniform mesh's topology and its two-sided distance to the
// fine surface stays within the tolerance (exact surface points — uniform
// vertices and grid-edge crossings — to the mesh; 15 samples per adaptive
// triangle to the uniform mesh). Prints triangles(adaptive) /
// triangles(uniform) and the measured distances.

#include <gtest/gtest.h>

#include <cstdio>

#include "engine/adaptive_contour.h"
#include "engine/generate_volume.h"
#include "engine/read_volume.h"
#include "tests/support/adaptive_checks.h"
#include "tests/support/dual_checks.h"
#include "tests/support/mesh_checks.h"

namespace isoray {
namespace {

TEST(AdaptiveContourTable, FiveVolumesFourTolerances) {
    struct Input {
        std::string spec;
        double iso;
    };
    std::vector<Input> inputs = {{"gen:sphere:128", 0.0},
                                 {"gen:torus:128", 0.0},
                                 {"gen:marschner-lobb:64", 0.5}};
    for (const char* name : {"nut.nhdr", "brainsmall.nhdr"})
        inputs.push_back({test::shared(name).string(), 0.0});
    std::printf("| volume | tol | triangles | ratio | fine→adaptive (excess) | "
                "adaptive→fine | uniform deviation |\n");
    for (Input& in : inputs) {
        const LoadedVolume lv = read_volume(in.spec, {});
        const VolumeView v = lv.volume.view();
        if (lv.suggested_isovalue) in.iso = *lv.suggested_isovalue;
        const IndexedMesh u =
            dual_contour(v, {.isovalue = in.iso, .close_boundary = true}).mesh;
        for (double tol : {0.1, 0.25, 0.5, 1.0}) {
            SCOPED_TRACE(in.spec + " tol " + std::to_string(tol));
            const AdaptiveContourResult a = adaptive_contour(
                v, {.isovalue = in.iso, .tolerance = tol, .close_boundary = true});
            test::expect_clean_closed(a.mesh);
            EXPECT_EQ(test::euler_characteristic(a.mesh),
                      test::euler_characteristic(u));
            EXPECT_EQ(test::connected_components(a.mesh),
                      test::connected_components(u));
            EXPECT_EQ(a.stats.pinched_faces, 0u);
            const test::TwoSided d =
                test::two_sided_distance(v, in.iso, true, u, a.mesh);
            EXPECT_LE(d.fine_to_adaptive, tol);
            EXPECT_LE(d.adaptive_to_fine, tol);
            std::printf("| %s | %.2f | %zu | %.3f | %.3f | %.3f | %.3f |\n",
                        lv.source.c_str(), tol, a.mesh.triangles.size(),
                        double(a.mesh.triangles.size()) /
                            double(u.triangles.size()),
                        d.fine_to_adaptive, d.adaptive_to_fine,
                        d.uniform_deviation);
        }
    }
}

}  // namespace
}  // namespace isoray
