// The chunked mesher: its bricks stitch into exactly the whole grid's mesh
// (mesh_region over every cell) on construction and after any sequence of
// random edits — ties, edits that change the grid's minimum (the padding),
// edits on the grid's box — and it reports as changed exactly the bricks
// whose meshes differ from before, found by remeshing every brick afresh.

#include "engine/region/chunked_mesher.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "engine/volume/generate_volume.h"
#include "tests/support/adaptive_checks.h"

namespace isoray {
namespace {

bool same_mesh(const RegionMesh& a, const RegionMesh& b) {
    return a.vertex_key == b.vertex_key && a.mesh.points_world == b.mesh.points_world &&
           a.mesh.triangles == b.mesh.triangles && a.mesh.quads == b.mesh.quads;
}

// Both stitched in key order, so equal meshes are equal vectors.
void expect_whole_mesh(const ChunkedMesher& m, const SampleSource& s,
                       const DualContourParams& p) {
    const RegionMesh whole = stitch_regions(std::vector<RegionMesh>{
        mesh_region(s, cell_grid(s.geometry(), p.close_boundary), p)});
    const RegionMesh got = m.stitched();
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

std::vector<DualContourParams> option_sets(double iso) {
    return {{.isovalue = iso, .close_boundary = true},
            {.isovalue = iso, .close_boundary = false},
            {.isovalue = iso, .faces = FaceKind::Quads, .close_boundary = true,
             .embedded = false}};
}

TEST(ChunkedMesher, BricksStitchToTheWholeMesh) {
    for (const char* spec : {"gen:sphere:30", "gen:gyroid:21", "gen:random:12:seed=3:levels=4"}) {
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        const double iso = std::string(spec).find("random") != std::string::npos
                               ? 0.5
                               : g.default_isovalue;
        const VolumeSource source(g.volume.view());
        for (const DualContourParams& p : option_sets(iso))
            for (int brick : {3, 8, 64}) {
                SCOPED_TRACE(brick);
                const ChunkedMesher m(source, {.mesh = p, .brick = brick});
                expect_whole_mesh(m, source, p);
                if (HasFailure()) return;
            }
    }
}

// A small sphere (a field source) inside a large grid: most bricks are
// skipped by the min/max test, and skipping them changes nothing.
TEST(ChunkedMesher, EmptyBricksAreSkippedByTheirRange) {
    VolumeGeometry geo;
    geo.dims = {48, 40, 44};
    const FieldSource source(geo, [](const Eigen::Vector3d& q) {
        return 9.5 - (q - Eigen::Vector3d(20.3, 18.1, 25.7)).norm();
    });
    const DualContourParams p{.isovalue = 0.0, .close_boundary = true};
    const ChunkedMesher m(source, {.mesh = p, .brick = 6});
    EXPECT_GT(m.stats().skipped, m.stats().bricks / 2);
    EXPECT_EQ(m.stats().skipped + m.stats().meshed, m.stats().bricks);
    std::size_t empty = 0;
    for (std::size_t b = 0; b < m.brick_count(); ++b)
        empty += m.brick_mesh(b).mesh.points_world.empty();
    EXPECT_GE(empty, m.stats().skipped);
    EXPECT_LT(empty, m.brick_count());
    expect_whole_mesh(m, source, p);
}

TEST(ChunkedMesher, RandomEditsKeepTheWholeMeshAndReportTheChangedBricks) {
    std::mt19937 rng(2112);
    for (int variant = 0; variant < 4; ++variant) {
        SCOPED_TRACE(variant);
        // Smooth random (0) and quantised (1: ties) fields, closed and open.
        Volume vol = test::upsampled_random(6, 4, 10 + variant);
        if (variant % 2 == 1)
            for (double& x : vol.samples<double>()) x = std::round(4 * x) / 4;
        const DualContourParams p{.isovalue = 0.5, .close_boundary = variant < 2};
        VolumeSource source(vol.view());
        const int brick = 4 + variant;
        ChunkedMesher m(source, {.mesh = p, .brick = brick});
        const Eigen::Vector3i dims = vol.geometry().dims;
        auto s = vol.samples<double>();
        std::size_t changed_total = 0;
        for (int edit = 0; edit < 8; ++edit) {
            // A random box (sometimes on the grid's box), set to random
            // quarter values (ties with iso) or, once, below the minimum.
            SampleBox box;
            for (int a = 0; a < 3; ++a) {
                box.dims[a] = std::uniform_int_distribution<int>(1, 5)(rng);
                box.lo[a] = std::uniform_int_distribution<int>(-1, dims[a] - 2)(rng);
            }
            std::uniform_int_distribution<int> level(0, 4);
            for (int k = box.lo.z(); k < box.lo.z() + box.dims.z(); ++k)
                for (int j = box.lo.y(); j < box.lo.y() + box.dims.y(); ++j)
                    for (int i = box.lo.x(); i < box.lo.x() + box.dims.x(); ++i) {
                        if (i < 0 || j < 0 || k < 0 || i >= dims.x() || j >= dims.y() ||
                            k >= dims.z())
                            continue;
                        s[vol.view().index(i, j, k)] =
                            edit == 5 ? -1.0 : 0.25 * level(rng);
                    }
            source.samples_changed();
            std::vector<RegionMesh> before;
            for (std::size_t b = 0; b < m.brick_count(); ++b) before.push_back(m.brick_mesh(b));
            const ChunkUpdate u = m.update(box);
            changed_total += u.changed.size();
            expect_whole_mesh(m, source, p);
            // Every brick's mesh is what meshing it afresh gives, and the
            // changed ones are exactly those that differ from before.
            std::vector<std::size_t> differ;
            for (std::size_t b = 0; b < m.brick_count(); ++b) {
                const RegionMesh fresh = mesh_region(source, m.brick_box(b), p);
                EXPECT_TRUE(same_mesh(fresh, m.brick_mesh(b))) << "brick " << b;
                if (!same_mesh(before[b], fresh)) differ.push_back(b);
            }
            EXPECT_EQ(u.changed, differ) << "edit " << edit;
            EXPECT_TRUE(std::is_sorted(u.remeshed.begin(), u.remeshed.end()));
            EXPECT_LT(u.remeshed.size(), m.brick_count());
            if (HasFailure()) return;
        }
        EXPECT_GT(changed_total, 0u);
    }
}

TEST(ChunkedMesher, OutputIsBitIdenticalForAnyThreadCount) {
    const GeneratedVolume g = generate_volume("gen:gyroid:33");
    const VolumeSource source(g.volume.view());
    DualContourParams p{.isovalue = g.default_isovalue, .close_boundary = true};
    p.policy = ExecutionPolicy::Sequential;
    const ChunkedMesher a(source, {.mesh = p, .brick = 8});
    p.policy = ExecutionPolicy::Parallel;
    const ChunkedMesher b(source, {.mesh = p, .brick = 8});
    ASSERT_EQ(a.brick_count(), b.brick_count());
    for (std::size_t k = 0; k < a.brick_count(); ++k)
        EXPECT_TRUE(same_mesh(a.brick_mesh(k), b.brick_mesh(k))) << k;
}

TEST(ChunkedMesher, BadInputIsRejected) {
    const GeneratedVolume g = generate_volume("gen:sphere:8");
    const VolumeSource source(g.volume.view());
    EXPECT_THROW(ChunkedMesher(source, {.mesh = {.isovalue = 0.5}, .brick = 0}), InvalidInput);
    EXPECT_THROW(ChunkedMesher(source, {.mesh = {.isovalue = std::nan("")}, .brick = 4}),
                 InvalidInput);
    // An edit outside the grid remeshes nothing.
    ChunkedMesher m(source, {.mesh = {.isovalue = g.default_isovalue}, .brick = 4});
    EXPECT_TRUE(m.update({{20, 20, 20}, {2, 2, 2}}).remeshed.empty());
}

}  // namespace
}  // namespace isoray
