// The embedded adaptive mesh over more seeds, tolerances and volumes than
// adaptive_embedded_test.cpp (the same checks,
// tests/support/adaptive_embedded_checks.h): smooth random and quantised
// fields at tolerances 0.25–4, analytic surfaces open and closed, quads,
// and the real volumes whose plain adaptive meshes cross themselves
// (brainsmall at 30.5, and at 30 where samples equal it).

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "engine/adaptive/adaptive_contour.h"
#include "engine/volume/generate_volume.h"
#include "engine/io/read_volume.h"
#include "tests/support/adaptive_checks.h"
#include "tests/support/adaptive_embedded_checks.h"
#include "tests/support/dual_checks.h"

namespace isoray {
namespace {

using test::expect_embedded_adaptive;

TEST(AdaptiveEmbeddedSweep, SmoothRandomFieldsAtEveryTolerance) {
    for (int seed = 1; seed <= 8; ++seed) {
        const Volume smooth = test::upsampled_random(5 + seed % 3, 2 + seed % 3, seed);
        for (double tol : {0.25, 1.0, 4.0})
            for (PlacementMode placement :
                 {PlacementMode::Projected, PlacementMode::Diagonal}) {
                SCOPED_TRACE("seed " + std::to_string(seed) + " tol " +
                             std::to_string(tol) + " placement " +
                             std::to_string(int(placement)));
                expect_embedded_adaptive(
                    smooth.view(), 0.5,
                    {.isovalue = 0.5, .tolerance = tol, .placement = placement});
                if (HasFailure()) return;
            }
    }
}

TEST(AdaptiveEmbeddedSweep, QuantisedTieFields) {
    for (int seed = 1; seed <= 6; ++seed) {
        Volume q = test::upsampled_random(6, 3, seed);
        for (double& x : q.samples<double>()) x = std::round(32 * x) / 32;
        for (double tol : {0.5, 2.0}) {
            SCOPED_TRACE("seed " + std::to_string(seed) + " tol " + std::to_string(tol));
            expect_embedded_adaptive(q.view(), 0.5, {.isovalue = 0.5, .tolerance = tol});
            if (HasFailure()) return;
        }
    }
}

TEST(AdaptiveEmbeddedSweep, AnalyticSurfacesOpenOrClosedTrianglesOrQuads) {
    for (const char* spec : {"gen:sphere:32", "gen:torus:32", "gen:gyroid:32",
                             "gen:tangle:28", "gen:marschner-lobb:25",
                             "gen:spheres:32"}) {
        const GeneratedVolume g = generate_volume(spec);
        for (double tol : {0.25, 2.0})
            for (bool close : {false, true})
                for (FaceKind faces : {FaceKind::Triangles, FaceKind::Quads}) {
                    SCOPED_TRACE(std::string(spec) + " tol " + std::to_string(tol) +
                                 (close ? " closed" : " open") +
                                 (faces == FaceKind::Quads ? " quads" : ""));
                    expect_embedded_adaptive(g.volume.view(), g.default_isovalue,
                                             {.isovalue = g.default_isovalue,
                                              .tolerance = tol,
                                              .faces = faces,
                                              .close_boundary = close},
                                             {.closed = false});
                    if (HasFailure()) return;
                }
    }
}

TEST(AdaptiveEmbeddedSweep, RealVolumes) {
    struct Input {
        const char* name;
        double iso;  // NaN: the file's suggested isovalue
        double tol;
        PlacementMode placement;
    };
    const double suggested = NAN;
    const auto projected = PlacementMode::Projected, diagonal = PlacementMode::Diagonal;
    std::vector<Input> inputs;
    for (const char* name : {"nut.nhdr", "heart.nhdr"})
        for (double tol : {0.25, 2.0})
            for (PlacementMode placement : {projected, diagonal})
                inputs.push_back({name, suggested, tol, placement});
    // brainsmall: 883 crossing pairs at 30.5 in its plain adaptive mesh at
    // 0.5, 879 at 2; at 30 samples equal the isovalue.
    inputs.push_back({"brainsmall.nhdr", suggested, 0.5, projected});
    inputs.push_back({"brainsmall.nhdr", suggested, 2.0, projected});
    inputs.push_back({"brainsmall.nhdr", suggested, 1.0, diagonal});
    inputs.push_back({"brainsmall.nhdr", 30.0, 1.0, projected});
    for (const Input& in : inputs) {
        const LoadedVolume lv = read_volume(test::shared(in.name).string(), {});
        const double iso = std::isnan(in.iso) ? lv.suggested_isovalue.value() : in.iso;
        SCOPED_TRACE(std::string(in.name) + " iso " + std::to_string(iso) + " tol " +
                     std::to_string(in.tol) + " placement " +
                     std::to_string(int(in.placement)));
        expect_embedded_adaptive(lv.volume.view(), iso,
                                 {.isovalue = iso, .tolerance = in.tol,
                                  .placement = in.placement},
                                 {.closed = false});
        if (HasFailure()) return;
    }
}

}  // namespace
}  // namespace isoray
