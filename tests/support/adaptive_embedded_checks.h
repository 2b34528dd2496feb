#pragma once
// Expectations for embedded adaptive meshes (AdaptiveContourParams::
// embedded): no crossing pair on the float32 file as read back, every
// coarse leaf's faces a cone from its vertex strictly inside the leaf to
// crossings on the leaf's boundary (against the result's octree leaf
// boxes), the uniform embedded mesh's surface (closed where it is,
// 2-manifold, χ, components), exact vertices.

#include <gtest/gtest.h>

#include <cmath>

#include "engine/adaptive/adaptive_contour.h"
#include "engine/uniform/dual_contour.h"
#include "octree/cell_key.h"
#include "tests/support/adaptive_checks.h"
#include "tests/support/crossing_checks.h"
#include "tests/support/dual_checks.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/temp_dir.h"
#include "tests/support/written_mesh_checks.h"

namespace isoray::test {


// Every face with a vertex in a coarse leaf L has that one vertex in L and
// its others on L's boundary (crossings on grid lines of L's faces, 1e-9
// voxel), and that vertex lies strictly inside L. Returns the coarse faces.
inline std::size_t expect_coarse_cones(const VolumeView& v,
                                const AdaptiveContourResult& a) {
    const IndexedMesh m = in_voxels(a.mesh, v);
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

struct EmbeddedExpected {
    bool closed = true;  // the surfaces cannot reach the box
};

// The checks every embedded adaptive mesh must pass; returns its stats.
inline AdaptiveContourStats expect_embedded_adaptive(const VolumeView& v, double iso,
                                     const AdaptiveContourParams& p,
                                     EmbeddedExpected e = {}) {
    const TempDir dir;
    const AdaptiveContourResult a = adaptive_contour(v, p);
    EXPECT_EQ(a.stats.folded_leaves, 0u);
    EXPECT_EQ(a.stats.pinched_faces, 0u);
    const IndexedMesh file = as_written(a.mesh, dir);
    if (p.faces == FaceKind::Triangles) {
        EXPECT_TRUE(file.quads.empty());
    }
    EXPECT_EQ(crossing_pairs(file), 0u);
    const bool closed = e.closed || p.close_boundary;
    if (closed) {
        EXPECT_TRUE(is_closed(file)) << describe(file);
    }
    EXPECT_TRUE(is_two_manifold(file)) << describe(file);
    // The uniform embedded mesh's surface.
    const DualContourResult u = dual_contour(
        v, {.isovalue = iso, .placement = p.placement, .faces = p.faces,
            .close_boundary = p.close_boundary});
    EXPECT_EQ(is_closed(file), is_closed(u.mesh));
    EXPECT_EQ(euler_characteristic(file), euler_characteristic(u.mesh));
    EXPECT_EQ(connected_components(file), connected_components(u.mesh));
    EXPECT_LE(a.mesh.triangles.size() + 2 * a.mesh.quads.size(),
              u.mesh.triangles.size() + 2 * u.mesh.quads.size());
    // Exact vertices: coarse ones by their ray, the others the uniform
    // mesh's (exact, or tie-perturbed and counted there).
    if (!p.close_boundary) {
        DualContourResult as_uniform;
        as_uniform.mesh = a.mesh;
        as_uniform.stats.tie_vertices = u.stats.tie_vertices;
        expect_exact_or_tie_perturbed(v, iso, as_uniform);
    }
    const std::size_t cones = expect_coarse_cones(v, a);
    EXPECT_EQ(cones > 0, a.stats.coarse_vertices > 0);
    return a.stats;
}

}  // namespace isoray::test
