#pragma once
//! \file
//! \brief Adaptive region meshing, phase 1: a brick's coarse leaves and
//! their vertices, decided from the brick's samples and a halo alone
//! (docs/regions.md, "Adaptive regions").
//!
//! The grid's cells are cut into bricks of AdaptiveRegionParams::brick³
//! cells from the cell grid's low corner (the last bricks on each axis are
//! cut short). Each brick is the root of its own octree: its leaves are the
//! adaptive mesher's (adaptive_contour.h, every round) run on a copy of the
//! brick with kBrickHalo cells around it, clipped to the grid, in which
//! cells outside the brick stay finest and leaves are at most kBrickHalo
//! cells. The halo holds every sample the leaf rules of a leaf of that size
//! read (a window of twice its size, and the faces around it), and it
//! keeps the copy's octree on the grid's lattice of kBrickHalo-cell blocks,
//! so the leaves of every brick form one octree forest.

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "engine/adaptive/adaptive_contour.h"
#include "engine/region/mesh_region.h"
#include "engine/volume/sample_source.h"

namespace isoray {

//! Cells of halo around a brick, and the largest leaf side.
inline constexpr int kBrickHalo = 8;

struct AdaptiveRegionParams {
    //! The mesh options (isovalue, tolerance, placement, faces,
    //! close_boundary, embedded, policy). max_leaf_cells is kBrickHalo.
    AdaptiveContourParams adaptive{};
    //! Cells per brick side: a power of two, at least kBrickHalo.
    int brick = 32;
    //! A level-of-detail field: the tolerance (voxels, finite, ≥ 0) of the
    //! brick with these cells; empty: adaptive.tolerance everywhere.
    std::function<double(const CellBox&)> brick_tolerance{};
    //! Called by mesh_region (one call at a time, from any thread) after
    //! each brick's leaves and each brick's mesh: (steps done, steps).
    std::function<void(std::size_t, std::size_t)> progress{};
};

//! A coarse leaf holding surface: its cells and its vertex.
struct BrickLeaf {
    Eigen::Vector3i lo = Eigen::Vector3i::Zero();  //!< first cell (grid cells)
    int size = 0;                                  //!< cells per side, 2..kBrickHalo
    Eigen::Vector3d position_world = Eigen::Vector3d::Zero();

    friend bool operator==(const BrickLeaf&, const BrickLeaf&) = default;
};

struct BrickLeavesStats {
    //! The copy's samples do not straddle the isovalue (not read at
    //! tolerance 0, where no leaf is coarse whatever the samples).
    bool skipped = false;
    double tolerance = 0;  //!< voxels, the brick's
    AdaptiveContourStats adaptive;  //!< of the run over the copy
};

struct BrickLeaves {
    //! Ordered by (lo.z, lo.y, lo.x); every other cell of the brick that
    //! holds surface is a finest leaf.
    std::vector<BrickLeaf> leaves;
    BrickLeavesStats stats;
};

//! The grid's bricks' cells: brick `index` (per axis, from 0).
CellBox brick_cells(const CellBox& grid, int brick, const Eigen::Vector3i& index);

//! The cells a brick is meshed from: the brick with kBrickHalo cells
//! around it, clipped to `grid`.
CellBox brick_copy_cells(const CellBox& grid, const CellBox& brick);

//! The number of bricks per axis.
Eigen::Vector3i brick_count(const CellBox& grid, int brick);

//! The brick `brick` (cells, from brick_cells) of the grid of `source`.
//! \throw InvalidInput for bad parameters (as adaptive_contour, a brick
//! size that is not a power of two ≥ kBrickHalo, a bad brick tolerance).
BrickLeaves decide_brick_leaves(const SampleSource& source, const CellBox& brick,
                                const AdaptiveRegionParams& params,
                                std::optional<double> padding = std::nullopt);

namespace detail {
//! \throw InvalidInput unless params.brick is a power of two ≥ kBrickHalo.
void check_brick_size(const AdaptiveRegionParams& params);

struct BrickFine;
//! decide_brick_leaves with the brick's fine meshes kept in `fine`: taken
//! from it when there, else computed and stored in it (null: neither).
BrickLeaves decide_brick_leaves(const SampleSource& source, const CellBox& brick,
                                const AdaptiveRegionParams& params,
                                std::optional<double> padding, BrickFine* fine);
}  // namespace detail

}  // namespace isoray
