#pragma once
// Shared by the simplify_mesh suites: a case (volume, isovalue, closed or
// open), its uniform mesh simplified, and the largest distances each way
// by the test's own oracles.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <set>
#include <string>
#include <vector>

#include "engine/mesh/simplify_mesh.h"
#include "engine/uniform/dual_contour.h"
#include "engine/volume/generate_volume.h"
#include "tests/support/adaptive_checks.h"
#include "tests/support/crossing_checks.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/mesh_distance.h"
#include "tests/support/volume_helpers.h"

namespace isoray::test {

struct Case {
    std::string name;
    Volume volume;
    double iso = 0;
    bool close = false;
};

inline Volume generated(const std::string& spec) { return generate_volume(spec).volume; }

struct Simplified {
    DualContourResult uniform;
    SimplifyMeshResult simplified;
};

inline Simplified simplify(const Case& c, double tol) {
    Simplified s;
    s.uniform = dual_contour(c.volume.view(), {.isovalue = c.iso, .close_boundary = c.close});
    s.simplified = simplify_mesh(c.volume.view(), s.uniform.mesh,
                                 {.isovalue = c.iso, .tolerance = tol, .close_boundary = c.close});
    return s;
}

// The largest distance each way (voxels): every exact surface point the
// test finds itself (grid-edge crossings, uniform vertices) to the mesh,
// and dense face samples (8 intervals a side) of the faces the uniform
// mesh does not have to the trilinear surface (newton_distance_to_surface,
// and for a sample it puts beyond `tolerance`, also the searched bound,
// the smaller of the two). Faces kept from the uniform mesh are as near as
// its own, which its suites test; on tie fields some lie on plateaus where
// neither oracle applies (f = iso over a whole cell).
struct Largest {
    double surface_to_mesh = 0;
    double mesh_to_surface = 0;
};

inline Largest largest_distances(const Case& c, const Simplified& s, double tolerance) {
    const VolumeView v = c.volume.view();
    const IndexedMesh m = in_voxels(s.simplified.mesh, v);
    const MeshDistance to_m(m, 1.0);
    Largest d;
    for (const auto& p : edge_crossings(v, c.iso, c.close))
        d.surface_to_mesh = std::max(d.surface_to_mesh, to_m(p));
    for (const auto& p : in_voxels(s.uniform.mesh, v).points_world)
        d.surface_to_mesh = std::max(d.surface_to_mesh, to_m(p));
    const Volume padded_ref = padded(v, value_range(v).min);
    const VolumeView ref = c.close ? padded_ref.view() : v;
    using Corners = std::array<std::array<double, 3>, 3>;
    const auto corners = [](const IndexedMesh& mesh, const std::array<std::uint32_t, 3>& t) {
        Corners k{};
        for (int i = 0; i < 3; ++i) {
            const auto& p = mesh.points_world[t[std::size_t(i)]];
            k[std::size_t(i)] = {p.x(), p.y(), p.z()};
        }
        std::sort(k.begin(), k.end());
        return k;
    };
    std::set<Corners> uniform_faces;
    for (const auto& t : s.uniform.mesh.triangles) uniform_faces.insert(corners(s.uniform.mesh, t));
    IndexedMesh changed;
    changed.points_world = s.simplified.mesh.points_world;
    for (const auto& t : s.simplified.mesh.triangles)
        if (!uniform_faces.count(corners(s.simplified.mesh, t))) changed.triangles.push_back(t);
    for (const auto& p : face_samples(changed, 8)) {
        double e = newton_distance_to_surface(ref, c.iso, p, d.mesh_to_surface);
        if (e > tolerance)
            e = std::min(e, searched_distance_to_surface(ref, c.iso, p, tolerance + 0.1));
        d.mesh_to_surface = std::max(d.mesh_to_surface, e);
    }
    return d;
}


// Closed where the uniform mesh is, 2-manifold, the uniform mesh's χ,
// components and boundary, no degenerate, duplicate or coincident
// elements, no crossing faces, fewer triangles.
inline void expect_topology_kept(const Simplified& s) {
    const IndexedMesh& u = s.uniform.mesh;
    const IndexedMesh& m = s.simplified.mesh;
    EXPECT_TRUE(is_two_manifold(m)) << describe(m);
    EXPECT_EQ(is_closed(m), is_closed(u));
    EXPECT_EQ(euler_characteristic(m), euler_characteristic(u));
    EXPECT_EQ(connected_components(m), connected_components(u));
    EXPECT_EQ(boundary_edge_count(m), boundary_edge_count(u));
    EXPECT_EQ(degenerate_face_count(m), 0u);
    EXPECT_EQ(duplicate_face_count(m), 0u);
    EXPECT_EQ(coincident_vertex_count(m), 0u);
    EXPECT_EQ(crossing_pairs(u), 0u);
    EXPECT_EQ(crossing_pairs(m), 0u);
    EXPECT_LT(m.triangles.size(), u.triangles.size());
}

// `s` (simplify(c, tol)) within `tol` both ways (the faces to the stage's
// surface points' 1e-6), and at least half of it one way.
inline void expect_within_tolerance(const Case& c, const Simplified& s, double tol) {
    const Largest d = largest_distances(c, s, tol);
    EXPECT_LE(d.surface_to_mesh, tol * (1 + 1e-9));
    EXPECT_LE(d.mesh_to_surface, tol + 1e-5);
    EXPECT_GE(std::max(d.surface_to_mesh, d.mesh_to_surface), tol / 2);
}

// The suites' properties at the tolerances they test: topology kept at
// 0.5 and 2 voxels; within the tolerance both ways at 0.25 and 1.
inline void expect_topology_kept_at_half_and_two(const Case& c) {
    for (const double tol : {0.5, 2.0}) {
        SCOPED_TRACE(c.name + " tolerance " + std::to_string(tol));
        expect_topology_kept(simplify(c, tol));
        if (::testing::Test::HasFailure()) return;
    }
}

inline void expect_within_tolerance_at_a_quarter_and_one(const Case& c) {
    for (const double tol : {0.25, 1.0}) {
        SCOPED_TRACE(c.name + " tolerance " + std::to_string(tol));
        expect_within_tolerance(c, simplify(c, tol), tol);
    }
}

// At tolerance 1 every vertex not of the uniform mesh (kept ones are exact
// or tie-perturbed as dual_contour's tests check) is a new root of the
// trilinear field, within 1e-9 voxels; there are some.
inline void expect_placed_vertices_on_the_trilinear_surface(const Case& c) {
    SCOPED_TRACE(c.name);
    const Simplified s = simplify(c, 1.0);
    EXPECT_GT(s.simplified.stats.placed_collapses, 0u);
    const Volume padded_ref = padded(c.volume.view(), value_range(c.volume.view()).min);
    const VolumeView ref = c.close ? padded_ref.view() : c.volume.view();
    std::set<std::array<double, 3>> input;
    for (const auto& p : s.uniform.mesh.points_world) input.insert({p.x(), p.y(), p.z()});
    double worst = 0;
    std::size_t placed = 0;
    for (const auto& p : s.simplified.mesh.points_world) {
        if (input.count({p.x(), p.y(), p.z()})) continue;
        ++placed;
        worst = std::max(worst, voxel_distance_to_surface(ref, c.iso, p));
    }
    EXPECT_GT(placed, 0u);
    EXPECT_LE(worst, 1e-9);
}

// An open case (its surface ends on the box) simplified at `tol` keeps
// every vertex of the uniform mesh's boundary, and no other.
inline void expect_boundary_on_the_box_kept(const Case& c, double tol) {
    const Simplified s = simplify(c, tol);
    const auto boundary_points = [](const IndexedMesh& m) {
        std::set<std::array<double, 3>> out;
        for (const auto& [edge, use] : edge_uses(m))
            if (use.count == 1)
                for (const std::uint32_t v : {edge.first, edge.second}) {
                    const auto& p = m.points_world[v];
                    out.insert({p.x(), p.y(), p.z()});
                }
        return out;
    };
    const auto before = boundary_points(s.uniform.mesh);
    EXPECT_FALSE(before.empty());
    EXPECT_EQ(boundary_points(s.simplified.mesh), before);
}

}  // namespace isoray::test
