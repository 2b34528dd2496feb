// The embedded dual mesh (DualContourParams::embedded, the default): no two
// faces cross, on the file as written, for random, quantised (tie),
// analytic and real volumes, both placements, triangles and quads; and it
// is the same surface as the dual mesh: closed, 2-manifold, the topology
// of the cell graph, exact vertices.
//
// Oracle: score_quality's exact (CGAL) search for intersecting face pairs,
// run on the mesh read back from a float32 PLY file by CGAL's reader.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "engine/uniform/dual_contour.h"
#include "engine/volume/generate_volume.h"
#include "engine/io/read_polygon_soup.h"
#include "engine/io/read_volume.h"
#include "engine/quality/score_quality.h"
#include "engine/io/write_mesh.h"
#include "tests/support/crossing_checks.h"
#include "tests/support/dual_checks.h"
#include "tests/support/temp_dir.h"
#include "tests/support/written_mesh_checks.h"

namespace isoray {
namespace {


// The checks every embedded mesh must pass; `closed` when its surfaces
// cannot reach the box.
void expect_embedded(const VolumeView& v, double iso, const DualContourParams& p,
                     bool closed) {
    const test::TempDir dir;
    const DualContourResult r = dual_contour(v, p);
    EXPECT_EQ(r.stats.tangled_pillows_left, 0u);
    EXPECT_EQ(r.stats.inconsistent_loops, 0u);
    const IndexedMesh file = test::as_written(r.mesh, dir);
    if (p.faces == FaceKind::Triangles) {
        EXPECT_TRUE(file.quads.empty());
    }
    EXPECT_EQ(test::crossing_pairs(file), 0u);
    if (closed) {
        EXPECT_TRUE(test::is_closed(file)) << test::describe(file);
    }
    EXPECT_TRUE(test::is_two_manifold(file)) << test::describe(file);
    // The same surface as the dual mesh: topology from the cells' own
    // classification (of the volume as given: not with close_boundary's
    // padding), and the dual mesh's χ and components.
    if (closed && !p.close_boundary) test::expect_glued_as_classified(v, iso, file);
    DualContourParams dual = p;
    dual.embedded = false;
    const IndexedMesh d = dual_contour(v, dual).mesh;
    EXPECT_EQ(test::euler_characteristic(file), test::euler_characteristic(d));
    EXPECT_EQ(test::connected_components(file), test::connected_components(d));
    // Exact vertices (on the volume's field: a padded one's are on its own).
    if (!p.close_boundary) test::expect_exact_or_tie_perturbed(v, iso, r);
}

TEST(EmbeddedMesh, RandomFieldsHaveNoCrossingFacesAndTheDualTopology) {
    // Noise: every configuration, tunnels in every few cells.
    std::size_t untangled = 0;
    for (int seed = 1; seed <= 24; ++seed) {
        const int n = 6 + seed % 9;
        const std::string spec = "gen:random:" + std::to_string(n) +
                                 ":seed=" + std::to_string(seed) + ":border=1";
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        for (PlacementMode placement :
             {PlacementMode::Projected, PlacementMode::Diagonal}) {
            DualContourParams p{.isovalue = 0.5, .placement = placement};
            expect_embedded(g.volume.view(), 0.5, p, true);
            untangled += dual_contour(g.volume.view(), p).stats.tangled_pillows;
        }
        if (HasFailure()) return;
    }
    // The pillow repair ran (a test of it, not only of easy cells).
    EXPECT_GT(untangled, 0u);
}

TEST(EmbeddedMesh, QuadsSplitEitherWayDoNotCross) {
    for (const char* spec : {"gen:random:12:seed=5:border=1",
                             "gen:random:14:seed=8:border=1", "gen:gyroid:24"}) {
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        expect_embedded(g.volume.view(), g.default_isovalue,
                        {.isovalue = g.default_isovalue, .faces = FaceKind::Quads},
                        g.name == "random");
    }
}

TEST(EmbeddedMesh, QuantisedTieFieldsHaveNoCrossingFaces) {
    // Samples equal to iso: edge crossings at samples, tie vertices.
    for (int seed = 1; seed <= 12; ++seed)
        for (int levels : {2, 3, 4}) {
            const std::string spec =
                "gen:random:" + std::to_string(6 + seed % 7) + ":seed=" +
                std::to_string(seed) + ":border=1:levels=" + std::to_string(levels);
            SCOPED_TRACE(spec);
            const GeneratedVolume g = generate_volume(spec);
            const double iso = 1.0 / levels;  // a sample value
            expect_embedded(g.volume.view(), iso, {.isovalue = iso}, true);
            if (HasFailure()) return;
        }
}

TEST(EmbeddedMesh, AnalyticSurfacesHaveNoCrossingFacesOpenOrClosed) {
    for (const char* spec : {"gen:sphere:24", "gen:torus:32", "gen:gyroid:32",
                             "gen:tangle:28", "gen:marschner-lobb:24",
                             "gen:spheres:32"}) {
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        for (bool close : {false, true})
            expect_embedded(g.volume.view(), g.default_isovalue,
                            {.isovalue = g.default_isovalue, .close_boundary = close},
                            close);
        if (HasFailure()) return;
    }
}

TEST(EmbeddedMesh, RealVolumesHaveNoCrossingFaces) {
    // nut: the diagonal placement's dual mesh crosses itself there (73
    // pairs); heart and the cryo-EM map: noisy scans with tunnels.
    for (const char* name : {"nut.nhdr", "heart.nhdr", "em_1c3w.nhdr"}) {
        SCOPED_TRACE(name);
        const LoadedVolume in = read_volume(test::shared(name).string(), {});
        const double iso = in.suggested_isovalue.value_or(0.0);
        for (PlacementMode placement :
             {PlacementMode::Projected, PlacementMode::Diagonal})
            expect_embedded(in.volume.view(), iso,
                            {.isovalue = iso, .placement = placement}, false);
        if (HasFailure()) return;
    }
}

}  // namespace
}  // namespace isoray
