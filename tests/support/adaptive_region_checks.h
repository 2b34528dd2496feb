#pragma once
// The adaptive region suites' small-grid comparison (mesh_adaptive_region_
// test.cpp on the smallest grids, mesh_adaptive_region_slow_test.cpp on
// larger ones).

#include <gtest/gtest.h>

#include <optional>
#include <random>
#include <string>
#include <vector>

#include "engine/region/mesh_adaptive_region.h"
#include "engine/volume/generate_volume.h"
#include "tests/support/adaptive_region_params.h"
#include "tests/support/region_checks.h"

namespace isoray::test {

// A sphere of n³ samples and a random field quantised to quarters at iso
// 0.5 (ties everywhere, no coarse leaf at tolerance 1), bricks of 8.
inline std::vector<Input> sphere_and_quantised_random(int n) {
    std::vector<Input> in;
    GeneratedVolume s = generate_volume("gen:sphere:" + std::to_string(n));
    in.push_back({"sphere", std::move(s.volume), s.default_isovalue, 8});
    GeneratedVolume q = generate_volume("gen:random:10:seed=3:levels=4:border=1");
    in.push_back({"quantised random", std::move(q.volume), 0.5, 8, false});
    return in;
}

// On each input's grid, open and closed, embedded and plain: tolerance 0
// is the uniform region mesh; at tolerance 2 the bricks meshed apart are
// one collapse over the forest of their leaves, and a random partition of
// the grid stitches to the whole mesh.
inline void expect_grids_match_the_uniform_mesh_the_forest_and_their_partitions(
    const std::vector<Input>& in, std::mt19937& rng) {
    for (const Input& x : in) {
        SCOPED_TRACE(x.name);
        const VolumeSource source(x.volume.view());
        for (bool close : {false, true})
            for (bool embedded : {true, false}) {
                const CellBox grid = cell_grid(x.volume.view().geometry, close);
                // Tolerance 0: the uniform region mesh.
                const AdaptiveRegionParams zero =
                    params_for(x, 0.0, close, embedded, FaceKind::Quads);
                SCOPED_TRACE(describe(zero));
                EXPECT_TRUE(canonical(mesh_region(source, grid, zero)) ==
                            canonical(mesh_region(
                                source, grid,
                                DualContourParams{.isovalue = x.iso, .faces = FaceKind::Quads,
                                                  .close_boundary = close,
                                                  .embedded = embedded})));
                // Tolerance 2: one collapse over the forest, and partitions.
                const AdaptiveRegionParams p = params_for(x, 2.0, close, embedded);
                const std::vector<BrickLeaf> forest = forest_of(source, grid, p);
                const RegionMesh whole = mesh_region(source, grid, p);
                if (x.coarsens) {
                    EXPECT_GT(forest.size(), 0u);
                }
                EXPECT_TRUE(canonical(whole) ==
                            canonical(detail::collapse_region(source, grid, grid, forest, p,
                                                              std::nullopt)));
                std::vector<RegionMesh> parts;
                for (const CellBox& b : random_partition(grid, 2, rng))
                    parts.push_back(mesh_region(source, b, p));
                EXPECT_TRUE(canonical(stitch_regions(parts)) == canonical(whole));
                if (::testing::Test::HasFailure()) return;
            }
    }
}

}  // namespace isoray::test
