// The chunked mesher: its bricks stitch into exactly the whole grid's mesh
// (mesh_region over every cell) on construction and after any sequence of
// random edits — ties, edits that change the grid's minimum (the padding),
// edits on the grid's box — and it reports as changed exactly the bricks
// whose meshes differ from before, found by remeshing every brick afresh;
// for the adaptive mesher after a new level of detail (its random edits are
// in chunked_mesher_slow_test.cpp).

#include "engine/region/chunked_mesher.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/region/mesh_adaptive_region.h"
#include "engine/volume/generate_volume.h"
#include "tests/support/adaptive_checks.h"
#include "tests/support/chunked_checks.h"

namespace isoray {
namespace {

using test::expect_whole_mesh;
using test::random_edit;
using test::same_mesh;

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
        std::size_t changed_total = 0;
        for (int edit = 0; edit < 8; ++edit) {
            // Quarter values (ties with iso), once below the minimum.
            const SampleBox box = random_edit(vol, rng, 5, 4, edit == 5);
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

// A camera move: only the bricks whose tolerance changed decide their
// leaves again, only bricks next to them are remeshed, and the result is
// the adaptive mesh with the new level of detail: closed, 2-manifold, the
// uniform mesh's topology.
TEST(ChunkedMesher, NewLevelOfDetailRemeshesOnlyTheBricksItReaches) {
    const GeneratedVolume g = generate_volume("gen:torus:48");
    const VolumeView v = g.volume.view();
    const VolumeSource source(v);
    const auto rings = [](Eigen::Vector3d eye) {
        return [eye](const CellBox& b) {
            const double d = (0.5 * (b.lo + b.hi).cast<double>() - eye).norm();
            return d < 12 ? 0.25 : d < 24 ? 1.0 : 4.0;
        };
    };
    AdaptiveRegionParams p;
    p.adaptive = {.isovalue = g.default_isovalue, .close_boundary = true};
    p.brick = 8;
    p.brick_tolerance = rings({4, 4, 24});
    ChunkedMesher m(source, {.adaptive = p});
    expect_whole_mesh(m, source, p);
    const ChunkUpdate u = m.set_level_of_detail(rings({44, 40, 24}));
    p.brick_tolerance = rings({44, 40, 24});
    expect_whole_mesh(m, source, p);
    EXPECT_GT(m.stats().decided, 0u);
    EXPECT_LT(m.stats().decided, m.brick_count());
    EXPECT_GT(u.changed.size(), 0u);
    EXPECT_LT(u.remeshed.size(), m.brick_count());
    const RegionMesh all = m.stitched();
    const IndexedMesh uniform = dual_contour(v, {.isovalue = g.default_isovalue,
                                                 .close_boundary = true}).mesh;
    EXPECT_TRUE(test::is_closed(all.mesh));
    EXPECT_TRUE(test::is_two_manifold(all.mesh));
    EXPECT_EQ(test::euler_characteristic(all.mesh), test::euler_characteristic(uniform));
    EXPECT_EQ(test::connected_components(all.mesh), test::connected_components(uniform));
    // The same field again changes nothing.
    const ChunkUpdate none = m.set_level_of_detail(rings({44, 40, 24}));
    EXPECT_TRUE(none.remeshed.empty());
    EXPECT_THROW(m.set_level_of_detail([](const CellBox&) { return -1.0; }), InvalidInput);
    expect_whole_mesh(m, source, p);
}

// Bricks at tolerance 0 next to adaptive ones (a player's exact ring): the
// leaves of exact bricks are none, the bricks whose copies hold no coarse
// leaf are remeshed only within the uniform reach of an edit, and after
// every random edit (smooth random and tie fields) the whole mesh is the
// adaptive mesh of the edited grid; an edit deep among exact bricks
// remeshes exactly the bricks the uniform chunked mesher remeshes.
TEST(ChunkedMesher, EditsAmongExactBricksRemeshTheUniformReachAndKeepTheWholeMesh) {
    std::mt19937 rng(77);
    for (int variant = 0; variant < 2; ++variant) {
        SCOPED_TRACE(variant);
        Volume vol = test::upsampled_random(8, 5, 40 + variant);  // 36³ samples
        if (variant == 1)
            for (double& x : vol.samples<double>()) x = std::round(4 * x) / 4;
        VolumeSource source(vol.view());
        AdaptiveRegionParams p;
        p.adaptive = {.isovalue = 0.5, .close_boundary = true};
        p.brick = 8;
        // Exact bricks below x = 31 (cells), 1 voxel beyond.
        p.brick_tolerance = [](const CellBox& b) { return b.lo.x() < 31 ? 0.0 : 1.0; };
        ChunkedMesher m(source, {.adaptive = p});
        ChunkedMesher u(source, {.mesh = {.isovalue = 0.5, .close_boundary = true}, .brick = 8});
        std::size_t coarse = 0;
        for (std::size_t b = 0; b < m.brick_count(); ++b) {
            if (m.brick_box(b).lo.x() < 31) {
                EXPECT_TRUE(m.brick_leaves(b).leaves.empty());
            } else {
                coarse += m.brick_leaves(b).leaves.size();
            }
        }
        if (variant == 0) {
            EXPECT_GT(coarse, 0u);  // (ties keep most cells finest)
        }
        expect_whole_mesh(m, source, p);
        if (HasFailure()) return;
        for (int edit = 0; edit < 4; ++edit) {
            SCOPED_TRACE("edit " + std::to_string(edit));
            // Every other edit deep among the exact bricks: no copy it
            // touches holds a coarse leaf.
            const int x = 3 + 2 * (edit / 2);
            SampleBox box;
            if (edit % 2 == 1) {
                box = random_edit(vol, rng, 4, 4, false);
            } else {
                box = {Eigen::Vector3i(x, 10, 12), Eigen::Vector3i(3, 3, 3)};
                auto v = vol.samples<double>();
                for (int k = 12; k < 15; ++k)
                    for (int j = 10; j < 13; ++j)
                        for (int i = x; i < x + 3; ++i)
                            v[vol.view().index(i, j, k)] = double(rng() % 5) / 4;
            }
            source.samples_changed();
            const ChunkUpdate a = m.update(box);
            const ChunkUpdate b = u.update(box);
            expect_whole_mesh(m, source, p);
            if (edit % 2 == 0) {
                EXPECT_EQ(a.remeshed, b.remeshed) << "edit " << edit;
            }
            if (HasFailure()) return;
        }
    }
}

// A level of detail staged and run a few jobs at a time (a frame budget)
// shows the old meshes until the commit, then the one-shot result (the
// random and tie fields are in chunked_mesher_slow_test.cpp).
TEST(ChunkedMesher, StagedLevelOfDetailShowsTheOldMeshesUntilCommittedThenTheOneShotOnes) {
    const GeneratedVolume g = generate_volume("gen:torus:24");
    EXPECT_GT(test::expect_staged_is_one_shot(g.volume, g.default_isovalue, {1, 3}), 0u);
}

// What the mesher keeps between changes changes no bit (a random field;
// the tie field is in chunked_mesher_slow_test.cpp).
TEST(ChunkedMesher, KeptWorkGivesTheSameMeshesAfterChangesAndEdits) {
    test::expect_kept_work_changes_no_bit(test::upsampled_random(4, 6, 40), 77);
}

// advance_until: a deadline already past runs one job, a far one runs
// them all, and the result is the one-shot change's.
TEST(ChunkedMesher, DeadlinesRunAtLeastOneJobAndEndAtTheSameMeshes) {
    const GeneratedVolume g = generate_volume("gen:torus:32");
    const VolumeSource source(g.volume.view());
    const auto fixed = [](double t) { return [t](const CellBox&) { return t; }; };
    AdaptiveRegionParams p;
    p.adaptive = {.isovalue = g.default_isovalue, .close_boundary = true};
    p.brick = 8;
    ChunkedMesher a(source, {.adaptive = p}), b(source, {.adaptive = p});
    StagedUpdate u = a.stage_level_of_detail(fixed(2.0));
    const auto past = std::chrono::steady_clock::now() - std::chrono::seconds(1);
    ASSERT_TRUE(u.deciding());
    EXPECT_EQ(a.advance_until(u, past), 1u);
    EXPECT_EQ(a.advance_until(u, past), 1u);
    EXPECT_EQ(u.jobs_done(), 2u);
    const std::size_t left = u.jobs_left();
    const auto far = std::chrono::steady_clock::now() + std::chrono::hours(1);
    EXPECT_GE(a.advance_until(u, far), left);
    ASSERT_TRUE(u.ready());
    const ChunkUpdate x = a.commit(std::move(u));
    const ChunkUpdate y = b.set_level_of_detail(fixed(2.0));
    EXPECT_EQ(x.remeshed, y.remeshed);
    EXPECT_EQ(x.changed, y.changed);
    for (std::size_t k = 0; k < a.brick_count(); ++k)
        EXPECT_TRUE(same_mesh(a.brick_mesh(k), b.brick_mesh(k))) << k;
}

// An update staged before the mesher changed, or by another mesher, is
// refused; a bad field stages nothing.
TEST(ChunkedMesher, StaleOrForeignStagedUpdatesAreRefused) {
    const GeneratedVolume g = generate_volume("gen:sphere:24");
    VolumeSource source(g.volume.view());
    AdaptiveRegionParams p;
    p.adaptive = {.isovalue = g.default_isovalue, .close_boundary = true};
    p.brick = 8;
    ChunkedMesher m(source, {.adaptive = p}), other(source, {.adaptive = p});
    const auto fixed = [](double t) { return [t](const CellBox&) { return t; }; };
    StagedUpdate u = m.stage_level_of_detail(fixed(2.0));
    EXPECT_THROW(other.advance(u, 1), std::logic_error);
    m.set_level_of_detail(fixed(1.0));
    EXPECT_THROW(m.advance(u, 1), std::logic_error);
    StagedUpdate v = m.stage_level_of_detail(fixed(2.0));
    m.advance(v, 0);
    m.update({{0, 0, 0}, {2, 2, 2}});  // an edit: v read the samples before it
    EXPECT_THROW(m.commit(std::move(v)), std::logic_error);
    EXPECT_THROW(m.stage_level_of_detail(fixed(-1.0)), InvalidInput);
    StagedUpdate none = m.stage_level_of_detail(fixed(1.0));
    EXPECT_TRUE(none.ready());
    EXPECT_TRUE(m.commit(std::move(none)).remeshed.empty());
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
