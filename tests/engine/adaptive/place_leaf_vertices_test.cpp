// Stage 5 (adapt), step 3: the coarse leaves' points against independent
// oracles — the trilinear interpolant by the tests' own formula
// (tests/support/volume_helpers.h), the leaf's box, and the crossings of
// each main diagonal of the leaf found by dense sampling and bisection.

#include "engine/adaptive/place_leaf_vertices.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "engine/adaptive/build_octree.h"
#include "engine/uniform/detail/fine_mesh.h"
#include "engine/volume/generate_volume.h"
#include "tests/support/adaptive_checks.h"
#include "tests/support/volume_helpers.h"

namespace isoray {
namespace {

// What place_leaf_vertices reads, built as adaptive_contour builds it
// (gtest reserves the name Setup).
struct Fixture {
    detail::FineMesh fine;
    FineSurface surface;
    BuildOctreeParams bp;
    BuildOctreeResult built;
    OctreeGridSampler grid;

    Fixture(const VolumeView& v, double iso, double tolerance)
        : fine(detail::dual_contour_with_cells(
              v, {.isovalue = iso, .faces = FaceKind::Quads, .embedded = false})),
          surface(index_fine_surface(v, fine, iso, false)),
          bp{.isovalue = iso, .tolerance = tolerance},
          built(build_octree(v, surface, fine.mesh, bp)),
          grid(v, surface.lo) {}

    PlaceLeafVerticesResult place(const octree::Octree& tree, double iso,
                                  PlacementMode mode,
                                  ExecutionPolicy policy = ExecutionPolicy::Parallel,
                                  std::vector<CoarseLeaf> previous = {},
                                  std::span<const octree::CellKey> keys = {}) const {
        return place_leaf_vertices(grid, surface, fine.mesh, tree,
                                   std::move(previous), keys,
                                   {.isovalue = iso, .placement = mode,
                                    .policy = policy});
    }
};

using Input = test::NamedVolume;

// Analytic, random (smooth and raw) and quantised (tie) fields.
std::vector<Input> inputs() {
    std::vector<Input> in;
    for (const char* spec : {"gen:sphere:40", "gen:torus:48"}) {
        GeneratedVolume g = generate_volume(spec);
        in.push_back({spec, std::move(g.volume), g.default_isovalue});
    }
    for (int seed = 1; seed <= 3; ++seed)
        in.push_back({"upsampled random " + std::to_string(seed),
                      test::upsampled_random(5 + seed, 6, seed), 0.5});
    // Ties: integer planes and a sphere's radius rounded to quarter voxels,
    // so many samples equal the isovalue exactly, on coarse flat regions.
    {
        VolumeGeometry geo;
        geo.dims = Eigen::Vector3i::Constant(33);
        Volume plane(geo, DType::Float64), sphere(geo, DType::Float64);
        for (int k = 0; k < 33; ++k)
            for (int j = 0; j < 33; ++j)
                for (int i = 0; i < 33; ++i) {
                    const std::size_t at = plane.view().index(i, j, k);
                    plane.samples<double>()[at] = i + 2 * j + 3 * k;
                    const double r = Eigen::Vector3d(i - 16, j - 16, k - 16).norm();
                    sphere.samples<double>()[at] = std::round(4 * r) / 4;
                }
        in.push_back({"integer plane", std::move(plane), 60});
        in.push_back({"quantised sphere", std::move(sphere), 11});
    }
    return in;
}

Eigen::Vector3d leaf_min(const octree::Octree& tree, const CoarseLeaf& c) {
    const octree::IndexBox b = octree::box_finest(tree.leaves()[c.leaf], tree.depth());
    return {double(b.min[0]), double(b.min[1]), double(b.min[2])};
}

double leaf_size(const octree::Octree& tree, const CoarseLeaf& c) {
    const octree::IndexBox b = octree::box_finest(tree.leaves()[c.leaf], tree.depth());
    return double(b.max[0] - b.min[0]);
}

TEST(PlaceLeafVertices, EveryPointIsOnTheTrilinearSurfaceInsideItsLeaf) {
    for (const Input& in : inputs()) {
        SCOPED_TRACE(in.name);
        const VolumeView v = in.volume.view();
        const Fixture s(v, in.iso, 1.0);
        for (PlacementMode mode : {PlacementMode::Projected, PlacementMode::Diagonal}) {
            SCOPED_TRACE(int(mode));
            const PlaceLeafVerticesResult r = s.place(s.built.tree, in.iso, mode);
            EXPECT_EQ(r.stats.placed, r.leaves.size());
            EXPECT_EQ(r.stats.coarse_vertices, r.leaves.size());
            std::size_t coarse_with_surface = 0;
            for (std::size_t l = 0; l < s.built.tree.leaf_count(); ++l) {
                const std::uint32_t k = r.coarse_of_leaf[l];
                if (k == kNotCoarse) continue;
                ++coarse_with_surface;
                EXPECT_EQ(r.leaves[k].leaf, l);
            }
            EXPECT_EQ(coarse_with_surface, r.leaves.size());
            for (const CoarseLeaf& c : r.leaves) {
                const Eigen::Vector3d p = c.position_index;
                EXPECT_LE(test::voxel_distance_to_surface(v, in.iso, v.to_world(p)),
                          1e-9);
                const Eigen::Vector3d m = leaf_min(s.built.tree, c);
                const double size = leaf_size(s.built.tree, c);
                EXPECT_GT(size, 1.0);
                for (int a = 0; a < 3; ++a) {
                    EXPECT_GE(p[a], m[a]);
                    EXPECT_LE(p[a], m[a] + size);
                }
            }
            if (HasFailure()) return;
        }
    }
}

// f − iso along the segment a → b (index space), by the tests' trilinear
// formula.
double relative_value(const VolumeView& v, double iso, const Eigen::Vector3d& p) {
    return test::trilinear_value(v, v.to_world(p)) - iso;
}

// The crossings of the surface with the segment a → b: sign changes
// (≥ iso positive) between `steps` samples, each bisected.
std::vector<Eigen::Vector3d> segment_crossings(const VolumeView& v, double iso,
                                               const Eigen::Vector3d& a,
                                               const Eigen::Vector3d& b, int steps) {
    std::vector<Eigen::Vector3d> out;
    const auto at = [&](double t) { return a + t * (b - a); };
    double t0 = 0, f0 = relative_value(v, iso, a);
    for (int i = 1; i <= steps; ++i) {
        const double t1 = double(i) / steps;
        const double f1 = relative_value(v, iso, at(t1));
        if ((f0 >= 0) != (f1 >= 0)) {
            double lo = t0, hi = t1;
            const bool lo_positive = f0 >= 0;
            for (int it = 0; it < 60; ++it) {
                const double mid = 0.5 * (lo + hi);
                ((relative_value(v, iso, at(mid)) >= 0) == lo_positive ? lo : hi) = mid;
            }
            out.push_back(at(0.5 * (lo + hi)));
        }
        t0 = t1;
        f0 = f1;
    }
    return out;
}

// Diagonal mode: the point is a crossing of one of the leaf's four main
// diagonals, and none of their crossings is nearer the mean of the leaf's
// fine vertices.
TEST(PlaceLeafVertices, DiagonalPointIsTheCrossingNearestTheLeafMean) {
    std::size_t checked = 0;
    for (const Input& in : inputs()) {
        SCOPED_TRACE(in.name);
        const VolumeView v = in.volume.view();
        const Fixture s(v, in.iso, 1.0);
        const octree::Octree& tree = s.built.tree;
        const PlaceLeafVerticesResult r = s.place(tree, in.iso, PlacementMode::Diagonal);
        // The fine vertices of each leaf, by their cells' coordinates.
        std::vector<Eigen::Vector3d> sum(tree.leaf_count(), Eigen::Vector3d::Zero());
        std::vector<int> count(tree.leaf_count(), 0);
        for (std::size_t x = 0; x < s.fine.mesh.points_world.size(); ++x) {
            const std::uint32_t c = s.surface.vertex_cell[x];
            if (c == kNoFineCell) continue;
            const FineCell& cell = s.surface.cells[c];
            const auto leaf = tree.find_leaf({cell.x, cell.y, cell.z});
            sum[leaf->index] += s.grid.to_index(s.fine.mesh.points_world[x]);
            ++count[leaf->index];
        }
        for (const CoarseLeaf& c : r.leaves) {
            ASSERT_GT(count[c.leaf], 0);
            if (c.is_fallback) continue;
            const Eigen::Vector3d q = sum[c.leaf] / double(count[c.leaf]);
            const Eigen::Vector3d m = leaf_min(tree, c);
            const double size = leaf_size(tree, c);
            double nearest = std::numeric_limits<double>::infinity();
            bool on_a_diagonal = false;
            for (int start : {0, 1, 2, 4}) {
                Eigen::Vector3d a = m, b = m;
                for (int ax = 0; ax < 3; ++ax)
                    (start >> ax & 1 ? a : b)[ax] += size;
                for (const Eigen::Vector3d& x :
                     segment_crossings(v, in.iso, a, b, 64 * int(size)))
                    nearest = std::min(nearest, (x - q).norm());
                // p = a + t·(b − a) for one t on this diagonal.
                const Eigen::Vector3d t =
                    (c.position_index - a).cwiseQuotient(b - a);
                on_a_diagonal |= t.maxCoeff() - t.minCoeff() < 1e-9;
            }
            EXPECT_TRUE(on_a_diagonal) << c.position_index.transpose();
            EXPECT_LE((c.position_index - q).norm(), nearest + 1e-6);
            ++checked;
        }
        if (HasFailure()) return;
    }
    // Cells with a sample at iso stay finest (build_octree.h, rule 1), so
    // the tie inputs have coarse leaves only away from their ties.
    EXPECT_GT(checked, 500u);
}

// A leaf's point depends on the leaf alone: after a refinement, placing
// with the last round's leaves gives what placing from scratch gives,
// placing only the leaves that are new.
TEST(PlaceLeafVertices, KeptLeavesGiveTheSamePointsAsPlacingAfresh) {
    std::size_t refined_inputs = 0;
    const std::vector<Input> all = inputs();
    for (const Input& in : all) {
        SCOPED_TRACE(in.name);
        const VolumeView v = in.volume.view();
        Fixture s(v, in.iso, 2.0);
        for (PlacementMode mode : {PlacementMode::Projected, PlacementMode::Diagonal}) {
            SCOPED_TRACE(int(mode));
            const PlaceLeafVerticesResult first = s.place(s.built.tree, in.iso, mode);
            refined_inputs += first.leaves.size() >= 3;
            if (first.leaves.size() < 3) continue;
            std::vector<octree::CellKey> keys, split;
            for (std::size_t k = 0; k < first.leaves.size(); ++k) {
                keys.push_back(s.built.tree.leaves()[first.leaves[k].leaf]);
                if (k % 3 == 0) split.push_back(keys.back());
            }
            const BuildOctreeResult refined =
                refine_octree(v, s.surface, s.fine.mesh, s.built, split, s.bp);
            const PlaceLeafVerticesResult fresh = s.place(refined.tree, in.iso, mode);
            const PlaceLeafVerticesResult kept = s.place(
                refined.tree, in.iso, mode, ExecutionPolicy::Parallel, first.leaves, keys);
            ASSERT_EQ(kept.leaves.size(), fresh.leaves.size());
            EXPECT_EQ(kept.coarse_of_leaf, fresh.coarse_of_leaf);
            EXPECT_EQ(fresh.stats.placed, fresh.leaves.size());
            EXPECT_EQ(kept.stats.placed + (first.leaves.size() - split.size()),
                      fresh.leaves.size());
            for (std::size_t k = 0; k < fresh.leaves.size(); ++k) {
                EXPECT_EQ(kept.leaves[k].position_index, fresh.leaves[k].position_index);
                EXPECT_EQ(kept.leaves[k].normal_world, fresh.leaves[k].normal_world);
                EXPECT_EQ(kept.leaves[k].leaf, fresh.leaves[k].leaf);
                EXPECT_EQ(kept.leaves[k].representative, fresh.leaves[k].representative);
            }
            EXPECT_EQ(kept.stats.diagonal_crossings, fresh.stats.diagonal_crossings);
            if (HasFailure()) return;
        }
    }
    EXPECT_GE(refined_inputs, 2 * (all.size() - 2));
}

TEST(PlaceLeafVertices, OutputIsBitIdenticalForAnyThreadCount) {
    for (const Input& in : inputs()) {
        SCOPED_TRACE(in.name);
        const Fixture s(in.volume.view(), in.iso, 1.0);
        for (PlacementMode mode : {PlacementMode::Projected, PlacementMode::Diagonal}) {
            const PlaceLeafVerticesResult a =
                s.place(s.built.tree, in.iso, mode, ExecutionPolicy::Sequential);
            const PlaceLeafVerticesResult b =
                s.place(s.built.tree, in.iso, mode, ExecutionPolicy::Parallel);
            ASSERT_EQ(a.leaves.size(), b.leaves.size());
            for (std::size_t k = 0; k < a.leaves.size(); ++k)
                EXPECT_EQ(a.leaves[k].position_index, b.leaves[k].position_index);
        }
    }
}

}  // namespace
}  // namespace isoray
