#pragma once
//! \file
//! \brief The embedded adaptive mesh's coarse cone vertex, chosen for its
//! rim: a step of adaptive_contour (step 4, after collapse_embedded).
//!
//! A coarse leaf's faces are a cone from its vertex over the chords of its
//! rim, all on the leaf's boundary (collapse_embedded.h). Any vertex
//! strictly inside the leaf keeps that cone embedded, so the vertex may
//! move along the leaf's surface piece to where the cone's triangles are
//! best: the fewest under kConeFitAngle, then the largest smallest angle
//! (detail::ConeScore). The search is the uniform mesher's cone fit
//! (PlacementParams::fit_cone) over a leaf: for up to detail::kConeFitRounds
//! rounds, an axis-parallel line through each of detail::kConeFitSteps points
//! from the current vertex toward each thin chord's midpoint, along the
//! axis where the finest field changes fastest there, stopping at the first
//! cone with no thin triangle. On such a line the
//! finest trilinear field is linear between grid planes, so each root is
//! one division: the vertex stays exactly on the finest surface.

#include <Eigen/Core>
#include <array>
#include <span>

#include "engine/adaptive/collapse_embedded.h"
#include "engine/adaptive/index_fine_surface.h"
#include "engine/adaptive/place_leaf_vertices.h"
#include "engine/detail/cone_score.h"
#include "engine/cell/place_points.h"
#include "octree/cell_key.h"
#include "octree/octree.h"
#include "octree/parallel.h"

namespace isoray {


struct FitLeafConeParams {
    double isovalue = 0.0;  //!< field units
    //! How far inside the leaf a moved vertex must lie once rounded to
    //! float32 (finest cells).
    double min_depth = 0.0;
};

struct FitLeafConeResult {
    Eigen::Vector3d apex_index = Eigen::Vector3d::Zero();  //!< octree index space
    bool moved = false;
    detail::ConeScore before, after;
};

//! Fits the cone of leaf `key` (octree of depth `depth` over `grid`) over
//! `chords` (world units), starting from its vertex `start_index`. A
//! candidate must lie `min_depth` inside the leaf after float32 rounding
//! and keep every cone triangle (vertex, p, q) facing along
//! `normal_world`; if the start does not, it is kept as it is.
FitLeafConeResult fit_leaf_cone(const OctreeGridSampler& grid, const octree::CellKey& key,
                                int depth, std::span<const detail::ConeChord> chords,
                                const Eigen::Vector3d& start_index,
                                const Eigen::Vector3d& normal_world,
                                const FitLeafConeParams& params);

struct FitLeafConesParams {
    double isovalue = 0.0;   //!< field units
    double min_depth = 0.0;  //!< as in FitLeafConeParams
    ExecutionPolicy policy = ExecutionPolicy::Parallel;
};

//! Every coarse leaf's cone (step 4 of adaptive_contour.h, after
//! collapse_embedded): each of `leaves` (coarse leaves of `tree`) gets as
//! apex_index its fit_leaf_cone vertex over its rim in `collapsed`, whose
//! chords join vertices of `embedded_fine`, starting from position_index.
//! Returns how many moved.
std::size_t fit_leaf_cones(const OctreeGridSampler& grid, const octree::Octree& tree,
                           const CollapseEmbeddedResult& collapsed,
                           const IndexedMesh& embedded_fine,
                           std::span<CoarseLeaf> leaves,
                           const FitLeafConesParams& params);

}  // namespace isoray
