#pragma once
// The chunked mesher suites' comparisons and edits.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "engine/region/chunked_mesher.h"
#include "engine/region/mesh_adaptive_region.h"
#include "engine/volume/volume.h"

namespace isoray::test {

inline bool same_mesh(const RegionMesh& a, const RegionMesh& b) {
    return a.vertex_key == b.vertex_key && a.mesh.points_world == b.mesh.points_world &&
           a.mesh.triangles == b.mesh.triangles && a.mesh.quads == b.mesh.quads;
}

// Both stitched in key order, so equal meshes are equal vectors.
inline void expect_same_stitched(const RegionMesh& got, const RegionMesh& whole) {
    EXPECT_EQ(got.vertex_key, whole.vertex_key);
    EXPECT_EQ(got.mesh.points_world, whole.mesh.points_world);
    // Faces in brick order against the whole grid's order: compare sorted.
    const auto sorted = [](auto v) {
        std::sort(v.begin(), v.end());
        return v;
    };
    EXPECT_EQ(sorted(got.mesh.triangles), sorted(whole.mesh.triangles));
    EXPECT_EQ(sorted(got.mesh.quads), sorted(whole.mesh.quads));
}

inline void expect_whole_mesh(const ChunkedMesher& m, const SampleSource& s,
                       const DualContourParams& p) {
    expect_same_stitched(m.stitched(), stitch_regions(std::vector<RegionMesh>{mesh_region(
                                           s, cell_grid(s.geometry(), p.close_boundary), p)}));
}

inline void expect_whole_mesh(const ChunkedMesher& m, const SampleSource& s,
                       const AdaptiveRegionParams& p) {
    expect_same_stitched(
        m.stitched(), mesh_region(s, cell_grid(s.geometry(), p.adaptive.close_boundary), p));
}

// Sets a random box of `vol` — up to `size` samples per axis, sometimes on
// the grid's box — to random multiples of 1 / levels in [0, 1] (ties with
// iso 0.5), or to −1, below the minimum; returns the box.
inline SampleBox random_edit(Volume& vol, std::mt19937& rng, int size, int levels,
                      bool below_minimum) {
    const Eigen::Vector3i dims = vol.geometry().dims;
    auto s = vol.samples<double>();
    SampleBox box;
    for (int a = 0; a < 3; ++a) {
        box.dims[a] = std::uniform_int_distribution<int>(1, size)(rng);
        box.lo[a] = std::uniform_int_distribution<int>(-1, dims[a] - 2)(rng);
    }
    std::uniform_int_distribution<int> level(0, levels);
    for (int k = box.lo.z(); k < box.lo.z() + box.dims.z(); ++k)
        for (int j = box.lo.y(); j < box.lo.y() + box.dims.y(); ++j)
            for (int i = box.lo.x(); i < box.lo.x() + box.dims.x(); ++i) {
                if (i < 0 || j < 0 || k < 0 || i >= dims.x() || j >= dims.y() || k >= dims.z())
                    continue;
                s[vol.view().index(i, j, k)] =
                    below_minimum ? -1.0 : double(level(rng)) / levels;
            }
    return box;
}

}  // namespace isoray::test
