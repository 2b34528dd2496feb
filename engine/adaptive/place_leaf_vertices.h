#pragma once
//! \file
//! \brief Stage 5 (adapt), step 3 of adaptive_contour.h: one vertex per
//! coarse leaf holding surface, by ray intersection with the finest
//! piecewise-trilinear field (the modes are described there). Internal to
//! the adaptive mesher; its tests read it.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/adaptive/index_fine_surface.h"
#include "engine/cell/place_points.h"
#include "engine/mesh/indexed_mesh.h"
#include "octree/octree.h"
#include "octree/parallel.h"

namespace isoray {

//! One coarse leaf holding surface. A round's array is built while the last
//! round's is alive: fields ordered so that only the tail pads.
struct CoarseLeaf {
    //! The leaf's point (step 3), octree index space (voxels); a function
    //! of the leaf alone.
    Eigen::Vector3d position_index = Eigen::Vector3d::Zero();
    //! Embedded meshes: the vertex of the leaf's cone, the point moved for
    //! the round's rim (fit_leaf_cone.h); else position_index.
    Eigen::Vector3d apex_index = Eigen::Vector3d::Zero();
    //! Sum of the leaf's fine faces' area vectors (world units²,
    //! unnormalised): the leaf's surface normal.
    Eigen::Vector3d normal_world = Eigen::Vector3d::Zero();
    std::uint32_t leaf = 0;                      //!< index into tree.leaves()
    std::uint32_t cell_begin = 0, cell_end = 0;  //!< FineSurface::cells range
    std::uint32_t representative = 0;            //!< smallest fine vertex
    std::int32_t crossings = 0;          //!< diagonal crossings found
    bool is_fallback = false;            //!< no diagonal crossing either
    bool is_projected_fallback = false;  //!< normal ray missed
};

//! Per tree leaf in PlaceLeafVerticesResult::coarse_of_leaf: not a coarse
//! leaf holding surface.
inline constexpr std::uint32_t kNotCoarse = 0xffffffffu;

struct PlaceLeafVerticesParams {
    double isovalue = 0.0;  //!< field units
    PlacementMode placement = PlacementMode::Projected;
    ExecutionPolicy policy = ExecutionPolicy::Parallel;
};

struct PlaceLeafVerticesStats {
    std::size_t coarse_vertices = 0;   //!< coarse leaves holding surface
    std::size_t placed = 0;            //!< of them, placed by this call
    std::size_t diagonal_crossings = 0;
    std::size_t vertex_fallbacks = 0;
    std::size_t projected_fallbacks = 0;
};

struct PlaceLeafVerticesResult {
    std::vector<CoarseLeaf> leaves;  //!< in leaf order
    //! Per leaf of the tree: its index in `leaves`, or kNotCoarse.
    std::vector<std::uint32_t> coarse_of_leaf;
    PlaceLeafVerticesStats stats;
};

//! The coarse leaves of `tree` (an octree over `surface`, whose fine mesh is
//! `fine`) that hold surface, each with its point. `previous` are the last
//! round's leaves (empty in the first round) and `previous_keys` their keys
//! in the same order: a leaf still in the tree keeps its point, which
//! depends on the leaf alone; `previous` is released once read.
PlaceLeafVerticesResult place_leaf_vertices(
    const OctreeGridSampler& grid, const FineSurface& surface,
    const IndexedMesh& fine, const octree::Octree& tree,
    std::vector<CoarseLeaf>&& previous,
    std::span<const octree::CellKey> previous_keys,
    const PlaceLeafVerticesParams& params);

}  // namespace isoray
