// The embedded adaptive mesh (AdaptiveContourParams::embedded, the
// default), at sizes the sanitizer jobs can run: no two faces cross on the
// file as written, for smooth random, quantised (tie), analytic and real
// volumes, both placements, triangles and quads, open and closed; every
// coarse leaf's faces are a cone from its vertex, strictly inside the leaf,
// to crossings on the leaf's boundary; and it is the surface of the
// uniform mesh it coarsens (tests/support/adaptive_embedded_checks.h).
// adaptive_embedded_slow_test.cpp repeats it over more seeds, tolerances
// and volumes.
//
// Oracles: score_quality's exact (CGAL) search for intersecting face pairs
// on the mesh read back from a float32 PLY file; the leaf boxes of the
// result's octree; brute-force sampling of the trilinear field for
// exactness (tests/support/volume_helpers.h).

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/adaptive/adaptive_contour.h"
#include "engine/volume/generate_volume.h"
#include "engine/io/read_volume.h"
#include "tests/support/adaptive_checks.h"
#include "tests/support/adaptive_embedded_checks.h"
#include "tests/support/dual_checks.h"

namespace isoray {
namespace {

using test::expect_embedded_adaptive;

// Smooth random topology: i.i.d. noise up-sampled, so that large regions
// coarsen and the leaves between them meet at every level difference.
TEST(AdaptiveEmbedded, SmoothRandomFieldsHaveNoCrossingFaces) {
    std::size_t coarse = 0, face_points = 0;
    for (int seed = 1; seed <= 3; ++seed) {
        const Volume smooth = test::upsampled_random(5 + seed % 3, 2 + seed % 3, seed);
        for (PlacementMode placement :
             {PlacementMode::Projected, PlacementMode::Diagonal}) {
            SCOPED_TRACE("seed " + std::to_string(seed) + " placement " +
                         std::to_string(int(placement)));
            const AdaptiveContourStats s = expect_embedded_adaptive(
                smooth.view(), 0.5,
                {.isovalue = 0.5, .tolerance = 1.0, .placement = placement});
            coarse += s.coarse_vertices;
            face_points += s.face_points;
            if (HasFailure()) return;
        }
    }
    // The collapse across face pieces ran, not only leaves of one level.
    EXPECT_GT(coarse, 20u);
    EXPECT_GT(face_points, 20u);
}

// Quantised to 1/32: samples equal to the isovalue 0.5 (ties) beside
// smooth regions that coarsen.
TEST(AdaptiveEmbedded, QuantisedTieFieldsHaveNoCrossingFaces) {
    std::size_t coarse = 0, ties = 0;
    for (int seed = 1; seed <= 2; ++seed) {
        Volume q = test::upsampled_random(6, 3, seed);
        for (double& x : q.samples<double>()) {
            x = std::round(32 * x) / 32;
            ties += x == 0.5;
        }
        SCOPED_TRACE("seed " + std::to_string(seed));
        coarse += expect_embedded_adaptive(q.view(), 0.5,
                                           {.isovalue = 0.5, .tolerance = 1.0})
                      .coarse_vertices;
    }
    EXPECT_GT(coarse, 0u);
    EXPECT_GT(ties, 0u);
}

TEST(AdaptiveEmbedded, AnalyticSurfacesHaveNoCrossingFacesOpenOrClosed) {
    for (const char* spec : {"gen:sphere:24", "gen:torus:32", "gen:gyroid:24"}) {
        const GeneratedVolume g = generate_volume(spec);
        for (bool close : {false, true}) {
            SCOPED_TRACE(std::string(spec) + (close ? " closed" : " open"));
            expect_embedded_adaptive(g.volume.view(), g.default_isovalue,
                                     {.isovalue = g.default_isovalue,
                                      .tolerance = 1.0,
                                      .close_boundary = close},
                                     {.closed = false});
        }
    }
}

TEST(AdaptiveEmbedded, QuadsSplitEitherWayDoNotCross) {
    const GeneratedVolume g = generate_volume("gen:torus:32");
    expect_embedded_adaptive(g.volume.view(), 0.0,
                             {.isovalue = 0.0, .tolerance = 2.0,
                              .faces = FaceKind::Quads},
                             {.closed = false});
    const Volume smooth = test::upsampled_random(6, 3, 4);
    expect_embedded_adaptive(smooth.view(), 0.5,
                             {.isovalue = 0.5, .tolerance = 1.0,
                              .faces = FaceKind::Quads});
}

TEST(AdaptiveEmbedded, RealVolumesHaveNoCrossingFaces) {
    // nut: its plain diagonal-placed mesh crosses itself.
    const LoadedVolume in = read_volume(test::shared("nut.nhdr").string(), {});
    const double iso = in.suggested_isovalue.value();
    for (PlacementMode placement : {PlacementMode::Projected, PlacementMode::Diagonal}) {
        SCOPED_TRACE(int(placement));
        expect_embedded_adaptive(in.volume.view(), iso,
                                 {.isovalue = iso, .tolerance = 1.0,
                                  .placement = placement},
                                 {.closed = false});
    }
}

}  // namespace
}  // namespace isoray
