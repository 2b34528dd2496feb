#pragma once
// Expectations shared by the adaptive-mesher suites: independent two-sided
// distances (tests/support/mesh_distance.h) in voxels, and smooth random
// fields made by trilinear up-sampling of i.i.d. noise.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <set>
#include <string>

#include "engine/adaptive/adaptive_contour.h"
#include "engine/uniform/dual_contour.h"
#include "engine/volume/generate_volume.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/mesh_distance.h"
#include "tests/support/volume_helpers.h"

namespace isoray::test {

// The mesh in index space (voxels) of `v`.
inline IndexedMesh in_voxels(IndexedMesh m, const VolumeView& v) {
    for (auto& p : m.points_world)
        p = (p - v.geometry.origin_world).cwiseQuotient(v.geometry.spacing_world);
    return m;
}

struct TwoSided {
    // Exact fine-surface points p (uniform vertices and every grid-edge
    // crossing): max of d(p, adaptive) − d(p, uniform), what coarsening
    // adds to the uniform mesh's own distance.
    double fine_to_adaptive = 0;
    double adaptive_to_fine = 0;  // adaptive face samples → uniform mesh
    // Samples of the adaptive faces with a coarse vertex (one that is not
    // a uniform mesh vertex) → the trilinear surface (padded with `close`),
    // by newton_distance_to_surface: what the tolerance bounds. Faces
    // between uniform vertices are chords of finest cells, as far from the
    // surface as the uniform mesh's own, whatever the tolerance.
    double adaptive_to_surface = 0;
    // max d(p, uniform) over the grid-edge crossings: the uniform mesh's own
    // deviation from the trilinear surface (its faces are chords).
    double uniform_deviation = 0;
};

// The crossings of the trilinear surface with the grid edges of v (exact:
// the field is linear along an edge), in voxels; with `close` the virtual
// padding layer of the volume's minimum is included (its walls).
inline std::vector<Eigen::Vector3d> edge_crossings(const VolumeView& v, double iso,
                                                   bool close) {
    const ValueRange r = value_range(v);
    const Eigen::Vector3i d = v.dims();
    const int lo = close ? -1 : 0;
    const auto value = [&](int i, int j, int k) {
        if (i < 0 || j < 0 || k < 0 || i >= d.x() || j >= d.y() || k >= d.z())
            return r.min;
        return v.value(i, j, k);
    };
    std::vector<Eigen::Vector3d> out;
    for (int k = lo; k < d.z() - lo; ++k)
        for (int j = lo; j < d.y() - lo; ++j)
            for (int i = lo; i < d.x() - lo; ++i) {
                const double t0 = value(i, j, k) - iso;
                for (int a = 0; a < 3; ++a) {
                    const int e[3] = {i + (a == 0), j + (a == 1), k + (a == 2)};
                    if (e[a] >= d[a] - lo) continue;
                    const double t1 = value(e[0], e[1], e[2]) - iso;
                    if ((t0 >= 0) == (t1 >= 0)) continue;
                    Eigen::Vector3d p(i, j, k);
                    p[a] += t0 / (t0 - t1);
                    out.push_back(p);
                }
            }
    return out;
}

// Both directions in voxels. The uniform mesh's vertices and the grid-edge
// crossings lie exactly on the finest trilinear surface; the uniform mesh's
// faces are chords between its vertices, up to `uniform_deviation` from it,
// so the bound checked is what the adaptive mesh adds to that (see the
// accuracy note in docs/adaptive.md).
inline TwoSided two_sided_distance(const VolumeView& v, double iso, bool close,
                                   const IndexedMesh& uniform,
                                   const IndexedMesh& adaptive) {
    const IndexedMesh u = in_voxels(uniform, v), a = in_voxels(adaptive, v);
    // Half-voxel buckets: a uniform mesh has about one triangle per voxel,
    // so the 27 buckets searched around a point hold a few dozen triangles.
    const MeshDistance to_a(a, 0.5), to_u(u, 0.5);
    TwoSided d;
    for (const auto& p : u.points_world)
        d.fine_to_adaptive = std::max(d.fine_to_adaptive, to_a(p));
    for (const auto& p : edge_crossings(v, iso, close)) {
        const double du = to_u(p);
        d.uniform_deviation = std::max(d.uniform_deviation, du);
        d.fine_to_adaptive = std::max(d.fine_to_adaptive, to_a(p) - du);
    }
    for (const auto& p : face_samples(a, 4))
        d.adaptive_to_fine = std::max(d.adaptive_to_fine, to_u(p));
    // The adaptive faces with a vertex that is not a uniform one (a coarse
    // leaf's), by position.
    std::set<std::array<double, 3>> uniform_points;
    for (const auto& p : uniform.points_world) uniform_points.insert({p.x(), p.y(), p.z()});
    IndexedMesh coarse;
    coarse.points_world = adaptive.points_world;
    for (const auto& t : all_triangles(adaptive))
        for (const std::uint32_t i : t) {
            const Eigen::Vector3d& p = adaptive.points_world[i];
            if (!uniform_points.count({p.x(), p.y(), p.z()})) {
                coarse.triangles.push_back(t);
                break;
            }
        }
    const Volume reference = close ? padded(v, value_range(v).min) : Volume();
    const VolumeView rv = close ? reference.view() : v;
    for (const auto& p : face_samples(coarse, 4)) {
        const double dd = newton_distance_to_surface(rv, iso, p, d.adaptive_to_surface);
        d.adaptive_to_surface = std::max(d.adaptive_to_surface, dd);
    }
    return d;
}

// Closed (where the uniform mesh is), 2-manifold, no duplicate or
// coincident vertices or faces, no degenerate face the uniform mesh does not
// have (tie fields can give it one), the uniform mesh's χ and component
// count, no pinched polygons or folds left, no more triangles.
inline void expect_same_topology_as_uniform(const VolumeView& v, double iso,
                                            double tol, bool close) {
    const DualContourResult u =
        dual_contour(v, {.isovalue = iso, .close_boundary = close});
    const AdaptiveContourResult a = adaptive_contour(
        v, {.isovalue = iso, .tolerance = tol, .close_boundary = close});
    EXPECT_EQ(is_closed(a.mesh), is_closed(u.mesh));
    EXPECT_TRUE(is_two_manifold(a.mesh)) << describe(a.mesh);
    EXPECT_LE(degenerate_face_count(a.mesh), degenerate_face_count(u.mesh));
    EXPECT_EQ(duplicate_face_count(a.mesh), 0u);
    EXPECT_EQ(coincident_vertex_count(a.mesh), 0u);
    EXPECT_EQ(euler_characteristic(a.mesh), euler_characteristic(u.mesh));
    EXPECT_EQ(connected_components(a.mesh), connected_components(u.mesh));
    EXPECT_EQ(boundary_edge_count(a.mesh) == 0,
              boundary_edge_count(u.mesh) == 0);
    EXPECT_EQ(a.stats.pinched_faces, 0u);
    EXPECT_EQ(a.stats.folded_leaves, 0u);
    EXPECT_LE(a.mesh.triangles.size(), u.mesh.triangles.size());
}

// Each tolerance of 0.1, 0.25, 0.5 and 1 voxel gives fewer triangles than
// the one before (the first fewer than the uniform mesh), and tolerance 1
// under a quarter of the uniform mesh's (open, embedded, triangles): on a
// surface flat enough for that reduction.
inline void expect_fewer_triangles_as_tolerance_grows(const VolumeView& v, double iso) {
    const std::size_t uniform =
        dual_contour(v, {.isovalue = iso, .faces = FaceKind::Triangles,
                         .close_boundary = false, .embedded = true})
            .mesh.triangles.size();
    std::size_t last = uniform;
    for (double tol : {0.1, 0.25, 0.5, 1.0}) {
        const std::size_t n =
            adaptive_contour(v, {.isovalue = iso, .tolerance = tol,
                                 .faces = FaceKind::Triangles,
                                 .close_boundary = false, .embedded = true})
                .mesh.triangles.size();
        EXPECT_LT(n, last) << tol;
        last = n;
    }
    EXPECT_LT(double(last), 0.25 * double(uniform));
}

// i.i.d. noise on an m³ lattice (bordered: the outer samples are 0, so
// every surface is closed), trilinearly up-sampled by `factor`: a random
// field with random topology and large smooth regions.
inline Volume upsampled_random(int m, int factor, int seed) {
    const GeneratedVolume g = generate_volume(
        "gen:random:" + std::to_string(m) + ":seed=" + std::to_string(seed) +
        ":border=1");
    const VolumeView c = g.volume.view();
    const int n = (m - 1) * factor + 1;
    VolumeGeometry geo;
    geo.dims = Eigen::Vector3i::Constant(n);
    Volume out(geo, DType::Float64);
    auto s = out.samples<double>();
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const Eigen::Vector3d p =
                    Eigen::Vector3d(i, j, k) / double(factor);
                s[out.view().index(i, j, k)] = trilinear_value(c, c.to_world(p));
            }
    return out;
}

}  // namespace isoray::test
