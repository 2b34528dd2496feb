#include "engine/region/decide_brick_leaves.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include "engine/adaptive/detail/adaptive_rounds.h"
#include "engine/exceptions.h"
#include "engine/region/detail/brick_fine.h"
#include "engine/region/detail/region_copy.h"

namespace isoray {

namespace detail {

void check_brick_size(const AdaptiveRegionParams& params) {
    if (params.brick < kBrickHalo || (params.brick & (params.brick - 1)) != 0)
        throw InvalidInput("adaptive regions: the brick size must be a power of two ≥ " +
                           std::to_string(kBrickHalo) + " cells");
}

}  // namespace detail

CellBox brick_cells(const CellBox& grid, int brick, const Eigen::Vector3i& index) {
    const Eigen::Vector3i lo = grid.lo + brick * index;
    return {lo, (lo + Eigen::Vector3i::Constant(brick)).cwiseMin(grid.hi)};
}

CellBox brick_copy_cells(const CellBox& grid, const CellBox& brick) {
    return {(brick.lo.array() - kBrickHalo).max(grid.lo.array()),
            (brick.hi.array() + kBrickHalo).min(grid.hi.array())};
}

Eigen::Vector3i brick_count(const CellBox& grid, int brick) {
    const Eigen::Vector3i n = (grid.hi - grid.lo).cwiseMax(0);
    return (n + Eigen::Vector3i::Constant(brick - 1)) / brick;
}

BrickLeaves decide_brick_leaves(const SampleSource& source, const CellBox& brick,
                                const AdaptiveRegionParams& params,
                                std::optional<double> padding) {
    return detail::decide_brick_leaves(source, brick, params, padding, nullptr);
}

BrickLeaves detail::decide_brick_leaves(const SampleSource& source, const CellBox& brick,
                                        const AdaptiveRegionParams& params,
                                        std::optional<double> padding, BrickFine* fine) {
    const VolumeGeometry& g = source.geometry();
    const AdaptiveContourParams& ap0 = params.adaptive;
    const CellBox grid = cell_grid(g, ap0.close_boundary);
    detail::check_region("decide_brick_leaves", g, grid, brick, ap0.isovalue);
    detail::check_brick_size(params);
    BrickLeaves out;
    const double tol = params.brick_tolerance ? params.brick_tolerance(brick) : ap0.tolerance;
    if (!(tol >= 0) || !std::isfinite(tol))
        throw InvalidInput("adaptive regions: a brick's tolerance must be a finite number "
                           "of voxels ≥ 0");
    out.stats.tolerance = tol;
    // At tolerance 0 every cell holding surface is split to the finest
    // level (the octree's rule), so no leaf is coarse: nothing to decide,
    // nor to read.
    if (brick.empty() || tol <= 0) return out;

    // The brick and its halo, in their own frame (positions from the
    // copy's first sample): the copy is the same whichever region asks, so
    // its leaves and vertices are too.
    const CellBox halo = brick_copy_cells(grid, brick);
    const detail::CellsCopy copy =
        detail::read_cells(source, halo, ap0.close_boundary, padding);
    VolumeView view = copy.volume.view();
    view.geometry.origin_world =
        g.origin_world + g.spacing_world.cwiseProduct(copy.samples.lo.cast<double>());
    const ValueRange range = value_range(view);
    if (!(range.min < ap0.isovalue && range.max >= ap0.isovalue)) {
        out.stats.skipped = true;
        return out;
    }

    AdaptiveContourParams ap = ap0;
    ap.tolerance = tol;
    ap.max_leaf_cells = kBrickHalo;
    ap.close_boundary = false;  // the copy holds the padding
    octree::IndexBox inside;
    for (std::size_t a = 0; a < 3; ++a) {
        const int axis = int(a);
        inside.min[a] = std::uint32_t(brick.lo[axis] - halo.lo[axis]);
        inside.max[a] = std::uint32_t(brick.hi[axis] - halo.lo[axis]);
    }
    std::optional<detail::FineMeshes> given;
    if (fine != nullptr) {
        if (!fine->leaves) fine->leaves = detail::fine_meshes(view, ap);
        given = *fine->leaves;
    }
    const detail::AdaptiveRounds r = detail::adaptive_rounds(view, ap, inside, std::move(given));
    out.stats.adaptive = r.stats;
    const int depth = r.tree.depth();
    out.leaves.reserve(r.coarse.leaves.size());
    for (const CoarseLeaf& c : r.coarse.leaves) {
        const octree::CellKey key = r.tree.leaves()[c.leaf];
        const octree::IndexXyz m = octree::min_corner_finest(key, depth);
        BrickLeaf b;
        b.lo = halo.lo + Eigen::Vector3i(int(m[0]), int(m[1]), int(m[2]));
        b.size = int(octree::size_finest(key, depth));
        b.position_world =
            r.grid->to_world(ap.embedded ? c.apex_index : c.position_index);
        if (!brick.contains(b.lo) ||
            !brick.contains(b.lo + Eigen::Vector3i::Constant(b.size - 1)))
            throw std::logic_error("decide_brick_leaves: a coarse leaf outside its brick");
        out.leaves.push_back(b);
    }
    std::sort(out.leaves.begin(), out.leaves.end(), [](const BrickLeaf& a, const BrickLeaf& b) {
        return std::tie(a.lo.z(), a.lo.y(), a.lo.x()) < std::tie(b.lo.z(), b.lo.y(), b.lo.x());
    });
    return out;
}

}  // namespace isoray
