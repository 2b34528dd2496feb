#pragma once
// The chunked mesher suites' comparisons and edits.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <random>
#include <stdexcept>
#include <string>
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

// A level of detail staged and run `batches` jobs at a time (each a run
// of its own): every brick shows its old mesh until the commit, then the
// remeshed and changed bricks, the stats, every brick's leaves and mesh
// equal the one-shot set_level_of_detail of a second mesher (rings of
// 0.25, 1 and 4 voxels around a corner, then the middle; bricks of 8).
// Returns the bricks changed, summed over the runs.
inline std::size_t expect_staged_is_one_shot(const Volume& volume, double iso,
                                             std::vector<std::size_t> batches) {
    const VolumeSource source(volume.view());
    const Eigen::Vector3d mid = 0.5 * volume.geometry().dims.cast<double>();
    const auto rings = [](Eigen::Vector3d eye) {
        return [eye](const CellBox& b) {
            const double d = (0.5 * (b.lo + b.hi).cast<double>() - eye).norm();
            return d < 10 ? 0.25 : d < 20 ? 1.0 : 4.0;
        };
    };
    AdaptiveRegionParams p;
    p.adaptive = {.isovalue = iso, .close_boundary = true};
    p.brick = 8;
    p.brick_tolerance = rings(Eigen::Vector3d::Zero());
    std::size_t changed = 0;
    for (const std::size_t batch : batches) {
        SCOPED_TRACE("batch " + std::to_string(batch));
        ChunkedMesher staged(source, {.adaptive = p});
        ChunkedMesher oneshot(source, {.adaptive = p});
        std::vector<RegionMesh> old;
        for (std::size_t b = 0; b < staged.brick_count(); ++b) old.push_back(staged.brick_mesh(b));
        StagedUpdate u = staged.stage_level_of_detail(rings(mid));
        std::size_t runs = 0;
        while (!u.ready()) {
            const std::size_t done = u.jobs_done();
            EXPECT_THROW(staged.commit(std::move(u)), std::logic_error);
            const std::size_t ran = staged.advance(u, batch);
            EXPECT_GE(ran, 1u);
            EXPECT_LE(ran, batch);
            if (ran == 0) return changed;
            EXPECT_EQ(u.jobs_done(), done + ran);
            if (u.ready()) EXPECT_EQ(u.jobs_left(), 0u);
            else EXPECT_GT(u.jobs_left(), 0u);
            ++runs;
            for (std::size_t b = 0; b < staged.brick_count(); ++b)
                EXPECT_TRUE(same_mesh(old[b], staged.brick_mesh(b))) << "brick " << b;
        }
        EXPECT_GT(runs, 1u);
        const ChunkUpdate a = staged.commit(std::move(u));
        const ChunkUpdate b = oneshot.set_level_of_detail(rings(mid));
        EXPECT_EQ(a.remeshed, b.remeshed);
        EXPECT_EQ(a.changed, b.changed);
        changed += a.changed.size();
        EXPECT_EQ(staged.stats().decided, oneshot.stats().decided);
        EXPECT_EQ(staged.stats().leaves_changed, oneshot.stats().leaves_changed);
        EXPECT_EQ(staged.stats().meshed, oneshot.stats().meshed);
        for (std::size_t k = 0; k < staged.brick_count(); ++k) {
            EXPECT_TRUE(same_mesh(staged.brick_mesh(k), oneshot.brick_mesh(k))) << k;
            EXPECT_EQ(staged.brick_leaves(k).leaves, oneshot.brick_leaves(k).leaves) << k;
        }
        if (batch == batches.front()) {  // the others give the same meshes
            p.brick_tolerance = rings(mid);
            expect_whole_mesh(staged, source, p);
            p.brick_tolerance = rings(Eigen::Vector3d::Zero());
        }
    }
    return changed;
}

// What the mesher keeps between changes (fine meshes, leaves by tolerance,
// meshes by the tolerances around) changes no bit: level-of-detail changes
// that come back to tolerances seen, and random edits of `vol` between
// them, give the meshes of a mesher that keeps nothing and of one whose
// 1-byte budget drops all; a tolerance seen again finds its work kept.
inline void expect_kept_work_changes_no_bit(Volume vol, unsigned seed) {
    std::mt19937 rng(seed);
    VolumeSource source(vol.view());
    const double side = double(vol.geometry().dims.maxCoeff());
    const auto rings = [side](Eigen::Vector3d eye) {
        return [eye, side](const CellBox& b) {
            const double d = (0.5 * (b.lo + b.hi).cast<double>() - eye).norm();
            return d < side / 3 ? 0.25 : d < 2 * side / 3 ? 1.0 : 4.0;
        };
    };
    AdaptiveRegionParams p;
    p.adaptive = {.isovalue = 0.5, .close_boundary = true};
    p.brick = 8;
    p.brick_tolerance = rings(Eigen::Vector3d::Zero());
    ChunkedMesher kept(source, {.adaptive = p});
    ChunkedMesher none(source, {.adaptive = p, .fine_cache_bytes = 0});
    ChunkedMesher tiny(source, {.adaptive = p, .fine_cache_bytes = 1});
    EXPECT_GT(kept.stats().fine_bytes, 0u);
    EXPECT_EQ(none.stats().fine_bytes, 0u);
    EXPECT_LE(tiny.stats().fine_bytes, 1u);
    const Eigen::Vector3d far = Eigen::Vector3d::Constant(side);
    const std::vector<Eigen::Vector3d> eyes = {far, Eigen::Vector3d::Zero(), far,
                                               Eigen::Vector3d::Zero()};
    std::size_t reused = 0;
    for (std::size_t step = 0; step < eyes.size(); ++step) {
        SCOPED_TRACE("step " + std::to_string(step));
        if (step == 3)  // edits before coming back
            for (int e = 0; e < 3; ++e) {
                const SampleBox box = random_edit(vol, rng, 4, 4, false);
                source.samples_changed();
                kept.update(box);
                none.update(box);
                tiny.update(box);
            }
        const ChunkUpdate a = kept.set_level_of_detail(rings(eyes[step]));
        const ChunkUpdate b = none.set_level_of_detail(rings(eyes[step]));
        const ChunkUpdate c = tiny.set_level_of_detail(rings(eyes[step]));
        EXPECT_EQ(a.changed, b.changed);
        EXPECT_EQ(a.changed, c.changed);
        if (step == 2) reused += kept.stats().fine_reused;
        EXPECT_EQ(none.stats().fine_reused, 0u);
        for (std::size_t k = 0; k < kept.brick_count(); ++k) {
            ASSERT_TRUE(same_mesh(kept.brick_mesh(k), none.brick_mesh(k))) << k;
            ASSERT_TRUE(same_mesh(tiny.brick_mesh(k), none.brick_mesh(k))) << k;
            ASSERT_EQ(kept.brick_leaves(k).leaves, none.brick_leaves(k).leaves) << k;
        }
    }
    EXPECT_GT(reused, 0u);
    p.brick_tolerance = rings(eyes.back());
    expect_whole_mesh(kept, source, p);
}

}  // namespace isoray::test
