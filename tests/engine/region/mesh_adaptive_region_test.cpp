// Adaptive regions, small cases (the whole-grid checks are in
// mesh_adaptive_region_slow_test.cpp): on small grids of several bricks,
// tolerance 0 is the uniform region mesh, the bricks meshed apart are one
// collapse over the forest of their leaves, and random partitions stitch;
// the same bits at any thread count; empty regions; bad parameters.

#include "engine/region/mesh_adaptive_region.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "engine/exceptions.h"
#include "engine/volume/generate_volume.h"
#include "tests/support/adaptive_region_checks.h"
#include "tests/support/adaptive_region_params.h"

namespace isoray {
namespace {

using test::Input;
using test::params_for;

// A 16³ sphere (two and three bricks a side, open and closed) and a
// quantised random field (the 20³ sphere is in
// mesh_adaptive_region_slow_test.cpp).
TEST(AdaptiveRegion, SmallGridsMatchTheUniformMeshTheForestAndTheirPartitions) {
    std::mt19937 rng(1221);
    test::expect_grids_match_the_uniform_mesh_the_forest_and_their_partitions(
        test::sphere_and_quantised_random(16), rng);
}

// A torus and a quantised random field (ties at the isovalue), parallel
// against sequential: also the adaptive region path's run under TSan.
TEST(AdaptiveRegion, SameBitsForAnyThreadCount) {
    for (const char* spec : {"gen:torus:40", "gen:random:14:seed=5:levels=4:border=1"}) {
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        const VolumeSource source(g.volume.view());
        for (bool embedded : {true, false}) {
            Input in{"field", Volume(), g.default_isovalue, 8};
            AdaptiveRegionParams p = params_for(in, 1.0, true, embedded);
            const CellBox grid = cell_grid(g.volume.view().geometry, true);
            const RegionMesh a = mesh_region(source, grid, p);
            p.adaptive.policy = ExecutionPolicy::Sequential;
            const RegionMesh b = mesh_region(source, grid, p);
            EXPECT_GT(a.mesh.triangles.size(), 0u);
            EXPECT_EQ(a.mesh.points_world, b.mesh.points_world);
            EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
            EXPECT_EQ(a.vertex_key, b.vertex_key);
        }
    }
}

TEST(AdaptiveRegion, EmptyBoxesAndBricksWithoutSurfaceGiveEmptyMeshes) {
    const GeneratedVolume g = generate_volume("gen:sphere:64");
    const VolumeSource source(g.volume.view());
    Input in{"sphere", Volume(), g.default_isovalue, 8};
    const AdaptiveRegionParams p = params_for(in, 1.0, true, true);
    const RegionMesh none = mesh_region(source, CellBox{{3, 3, 3}, {3, 9, 9}}, p);
    EXPECT_TRUE(none.mesh.points_world.empty());
    // A corner brick: the sphere (radius 0.4 of the box) misses it and its
    // halo.
    const RegionMesh corner = mesh_region(source, CellBox{{-1, -1, -1}, {7, 7, 7}}, p);
    EXPECT_TRUE(corner.mesh.points_world.empty());
    EXPECT_TRUE(corner.mesh.triangles.empty());
    const BrickLeaves far = decide_brick_leaves(source, CellBox{{-1, -1, -1}, {7, 7, 7}}, p);
    EXPECT_TRUE(far.stats.skipped);
}

TEST(AdaptiveRegion, BadParametersAreInvalidInput) {
    const GeneratedVolume g = generate_volume("gen:sphere:20");
    const VolumeSource source(g.volume.view());
    const CellBox grid = cell_grid(g.volume.view().geometry, false);
    Input in{"sphere", Volume(), g.default_isovalue, 8};
    AdaptiveRegionParams p = params_for(in, 1.0, false, true);
    for (int brick : {0, 4, 12, -8}) {
        p.brick = brick;
        EXPECT_THROW(mesh_region(source, grid, p), InvalidInput) << brick;
    }
    p.brick = 8;
    for (double tol : {-1.0, std::nan(""), HUGE_VAL}) {
        p.brick_tolerance = [tol](const CellBox&) { return tol; };
        EXPECT_THROW(mesh_region(source, grid, p), InvalidInput) << tol;
    }
    p.brick_tolerance = {};
    EXPECT_THROW(mesh_region(source, CellBox{{0, 0, 0}, {20, 5, 5}}, p), InvalidInput);
    p.adaptive.isovalue = std::nan("");
    EXPECT_THROW(mesh_region(source, grid, p), InvalidInput);
}

}  // namespace
}  // namespace isoray
