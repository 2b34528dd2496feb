#pragma once
// Expectations shared by the adaptive-mesher suites: independent two-sided
// distances (tests/support/mesh_distance.h) in voxels, and smooth random
// fields made by trilinear up-sampling of i.i.d. noise.

#include <gtest/gtest.h>

#include <string>

#include "engine/adaptive_contour.h"
#include "engine/dual_contour.h"
#include "engine/generate_volume.h"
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
    double fine_to_adaptive = 0;  // uniform vertices (exact) → adaptive mesh
    double adaptive_to_fine = 0;  // adaptive face samples → uniform mesh
};

// Both directions in voxels. The uniform mesh's vertices lie exactly on the
// finest trilinear surface; its faces are chords between them, so direction
// two measures against that chord surface (see the README's accuracy note).
inline TwoSided two_sided_distance(const VolumeView& v, const IndexedMesh& uniform,
                                   const IndexedMesh& adaptive) {
    const IndexedMesh u = in_voxels(uniform, v), a = in_voxels(adaptive, v);
    const MeshDistance to_a(a, 2.0), to_u(u, 2.0);
    TwoSided d;
    for (const auto& p : u.points_world)
        d.fine_to_adaptive = std::max(d.fine_to_adaptive, to_a(p));
    for (const auto& p : face_samples(a, 4))
        d.adaptive_to_fine = std::max(d.adaptive_to_fine, to_u(p));
    return d;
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
