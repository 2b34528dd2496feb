// The embedded adaptive mesh (AdaptiveContourParams::embedded, the
// default): no two faces cross, on the file as written, for smooth random,
// quantised (tie), analytic and real volumes, both placements, triangles
// and quads, open and closed, from fine to coarse tolerances; every coarse
// leaf's faces form a cone from its vertex, strictly inside the leaf, to
// crossings on the leaf's boundary; and it is the surface of the uniform
// mesh it coarsens: closed where that is, 2-manifold, its χ and
// components, exact vertices.
//
// Oracles: score_quality's exact (CGAL) search for intersecting face pairs
// on the mesh read back from a float32 PLY file; the leaf boxes of the
// result's octree; brute-force sampling of the trilinear field for
// exactness (tests/support/volume_helpers.h).

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/adaptive_contour.h"
#include "engine/generate_volume.h"
#include "engine/read_polygon_soup.h"
#include "engine/read_volume.h"
#include "engine/write_mesh.h"
#include "octree/cell_key.h"
#include "tests/support/adaptive_checks.h"
#include "tests/support/crossing_checks.h"
#include "tests/support/dual_checks.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/temp_dir.h"
#include "tests/support/volume_helpers.h"
#include "tests/support/written_mesh_checks.h"

namespace isoray {
namespace {

// The mesh as a float32 binary PLY holds it, read back.
IndexedMesh as_written(const IndexedMesh& m, const test::TempDir& dir) {
    test::AsWritten w = test::as_written_float32(m, dir.path() / "mesh.ply");
    EXPECT_EQ(w.degenerate_faces, 0u);
    return std::move(w.mesh);
}

// Every face with a vertex in a coarse leaf L has that one vertex in L and
// its others on L's boundary (crossings on grid lines of L's faces, 1e-9
// voxel), and that vertex lies strictly inside L. Returns the coarse faces.
std::size_t expect_coarse_cones(const VolumeView& v,
                                const AdaptiveContourResult& a) {
    const IndexedMesh m = test::in_voxels(a.mesh, v);
    const int depth = a.tree.depth();
    std::size_t cones = 0;
    const auto check = [&](const std::uint32_t* f, int n) {
        for (int i = 0; i < n; ++i) {
            const std::uint32_t l = a.vertex_leaf[f[i]];
            if (l == kNoLeaf || a.tree.leaves()[l].level == depth) continue;
            ++cones;
            const octree::CellKey key = a.tree.leaves()[l];
            const octree::IndexBox box = octree::box_finest(key, depth);
            const auto inside = [&](const Eigen::Vector3d& p, double by) {
                for (int ax = 0; ax < 3; ++ax)
                    if (!(p[ax] > double(box.min[std::size_t(ax)]) + a.lo + by &&
                          p[ax] < double(box.max[std::size_t(ax)]) + a.lo - by))
                        return false;
                return true;
            };
            EXPECT_TRUE(inside(m.points_world[f[i]], 0.0));
            for (int k = 1; k < n; ++k) {
                const std::uint32_t w = f[(i + k) % n];
                EXPECT_EQ(a.vertex_leaf[w], kNoLeaf) << "two leaf vertices";
                const Eigen::Vector3d& p = m.points_world[w];
                // In L's closed box, on one of its faces.
                bool on_face = false;
                for (int ax = 0; ax < 3; ++ax) {
                    const double lo = double(box.min[std::size_t(ax)]) + a.lo;
                    const double hi = double(box.max[std::size_t(ax)]) + a.lo;
                    EXPECT_GE(p[ax], lo - 1e-9);
                    EXPECT_LE(p[ax], hi + 1e-9);
                    on_face |= std::abs(p[ax] - lo) <= 1e-9 ||
                               std::abs(p[ax] - hi) <= 1e-9;
                }
                EXPECT_TRUE(on_face) << p.transpose();
            }
            return;
        }
    };
    for (const auto& t : a.mesh.triangles) check(t.data(), 3);
    for (const auto& q : a.mesh.quads) check(q.data(), 4);
    return cones;
}

struct Expected {
    bool closed = true;  // the surfaces cannot reach the box
};

// The checks every embedded adaptive mesh must pass; returns its stats.
AdaptiveContourStats expect_embedded(const VolumeView& v, double iso,
                                     const AdaptiveContourParams& p,
                                     Expected e = {}) {
    const test::TempDir dir;
    const AdaptiveContourResult a = adaptive_contour(v, p);
    EXPECT_EQ(a.stats.folded_leaves, 0u);
    EXPECT_EQ(a.stats.pinched_faces, 0u);
    const IndexedMesh file = as_written(a.mesh, dir);
    if (p.faces == FaceKind::Triangles) {
        EXPECT_TRUE(file.quads.empty());
    }
    EXPECT_EQ(test::crossing_pairs(file), 0u);
    const bool closed = e.closed || p.close_boundary;
    if (closed) {
        EXPECT_TRUE(test::is_closed(file)) << test::describe(file);
    }
    EXPECT_TRUE(test::is_two_manifold(file)) << test::describe(file);
    // The uniform embedded mesh's surface.
    const DualContourResult u = dual_contour(
        v, {.isovalue = iso, .placement = p.placement, .faces = p.faces,
            .close_boundary = p.close_boundary});
    EXPECT_EQ(test::is_closed(file), test::is_closed(u.mesh));
    EXPECT_EQ(test::euler_characteristic(file), test::euler_characteristic(u.mesh));
    EXPECT_EQ(test::connected_components(file), test::connected_components(u.mesh));
    EXPECT_LE(a.mesh.triangles.size() + 2 * a.mesh.quads.size(),
              u.mesh.triangles.size() + 2 * u.mesh.quads.size());
    // Exact vertices: coarse ones by their ray, the others the uniform
    // mesh's (exact, or tie-perturbed and counted there).
    if (!p.close_boundary) {
        DualContourResult as_uniform;
        as_uniform.mesh = a.mesh;
        as_uniform.stats.tie_vertices = u.stats.tie_vertices;
        test::expect_exact_or_tie_perturbed(v, iso, as_uniform);
    }
    const std::size_t cones = expect_coarse_cones(v, a);
    EXPECT_EQ(cones > 0, a.stats.coarse_vertices > 0);
    return a.stats;
}

// Smooth random topology: i.i.d. noise up-sampled, so that large regions
// coarsen and the leaves between them meet at every level difference.
TEST(AdaptiveEmbedded, SmoothRandomFieldsHaveNoCrossingFacesAtAnyTolerance) {
    std::size_t coarse = 0, face_points = 0;
    for (int seed = 1; seed <= 8; ++seed) {
        const int m = 5 + seed % 3, factor = 2 + seed % 3;
        const Volume smooth = test::upsampled_random(m, factor, seed);
        for (double tol : {0.25, 1.0, 4.0})
            for (PlacementMode placement :
                 {PlacementMode::Projected, PlacementMode::Diagonal}) {
                SCOPED_TRACE("seed " + std::to_string(seed) + " tol " +
                             std::to_string(tol) + " placement " +
                             std::to_string(int(placement)));
                const AdaptiveContourStats s = expect_embedded(
                    smooth.view(), 0.5,
                    {.isovalue = 0.5, .tolerance = tol, .placement = placement});
                coarse += s.coarse_vertices;
                face_points += s.face_points;
                if (HasFailure()) return;
            }
    }
    // The collapse across face pieces ran, not only leaves of one level.
    EXPECT_GT(coarse, 100u);
    EXPECT_GT(face_points, 100u);
}

// Quantised to 1/32: samples equal to the isovalue 0.5 (ties) beside
// flat regions that coarsen.
TEST(AdaptiveEmbedded, QuantisedTieFieldsHaveNoCrossingFaces) {
    std::size_t coarse = 0, ties = 0;
    for (int seed = 1; seed <= 6; ++seed) {
        Volume q = test::upsampled_random(6, 3, seed);
        for (double& x : q.samples<double>()) {
            x = std::round(32 * x) / 32;
            ties += x == 0.5;
        }
        for (double tol : {0.5, 2.0}) {
            SCOPED_TRACE("seed " + std::to_string(seed) + " tol " +
                         std::to_string(tol));
            coarse += expect_embedded(q.view(), 0.5, {.isovalue = 0.5, .tolerance = tol})
                          .coarse_vertices;
            if (HasFailure()) return;
        }
    }
    EXPECT_GT(coarse, 0u);
    EXPECT_GT(ties, 0u);
}

TEST(AdaptiveEmbedded, AnalyticSurfacesHaveNoCrossingFacesOpenOrClosed) {
    for (const char* spec : {"gen:sphere:32", "gen:torus:32", "gen:gyroid:32",
                             "gen:tangle:28", "gen:marschner-lobb:25",
                             "gen:spheres:32"}) {
        const GeneratedVolume g = generate_volume(spec);
        for (double tol : {0.25, 2.0})
            for (bool close : {false, true}) {
                SCOPED_TRACE(std::string(spec) + " tol " + std::to_string(tol) +
                             (close ? " closed" : " open"));
                expect_embedded(g.volume.view(), g.default_isovalue,
                                {.isovalue = g.default_isovalue,
                                 .tolerance = tol,
                                 .close_boundary = close},
                                {.closed = false});
                if (HasFailure()) return;
            }
    }
}

TEST(AdaptiveEmbedded, QuadsSplitEitherWayDoNotCross) {
    for (const char* spec : {"gen:torus:32", "gen:gyroid:32"}) {
        const GeneratedVolume g = generate_volume(spec);
        for (double tol : {0.5, 2.0}) {
            SCOPED_TRACE(std::string(spec) + " tol " + std::to_string(tol));
            expect_embedded(g.volume.view(), g.default_isovalue,
                            {.isovalue = g.default_isovalue,
                             .tolerance = tol,
                             .faces = FaceKind::Quads},
                            {.closed = false});
        }
    }
    const Volume smooth = test::upsampled_random(6, 3, 4);
    expect_embedded(smooth.view(), 0.5,
                    {.isovalue = 0.5, .tolerance = 1.0, .faces = FaceKind::Quads});
}

TEST(AdaptiveEmbedded, RealVolumesHaveNoCrossingFaces) {
    // nut: its plain diagonal-placed mesh crosses itself; heart: a noisy
    // scan with tunnels.
    for (const char* name : {"nut.nhdr", "heart.nhdr"}) {
        const LoadedVolume in = read_volume(test::shared(name).string(), {});
        const double iso = in.suggested_isovalue.value_or(0.0);
        for (PlacementMode placement :
             {PlacementMode::Projected, PlacementMode::Diagonal})
            for (double tol : {0.5, 2.0}) {
                SCOPED_TRACE(std::string(name) + " tol " + std::to_string(tol) +
                             " placement " + std::to_string(int(placement)));
                expect_embedded(in.volume.view(), iso,
                                {.isovalue = iso, .tolerance = tol,
                                 .placement = placement},
                                {.closed = false});
                if (HasFailure()) return;
            }
    }
}

}  // namespace
}  // namespace isoray
