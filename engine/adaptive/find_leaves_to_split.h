#pragma once
//! \file
//! \brief Stage 5 (adapt), step 5 of adaptive_contour.h: the coarse leaves
//! a round's mesh asks to split. A fold is a coarse vertex one of whose
//! faces faces against its leaf's surface normal; a leaf is too far when
//! the exact surface inside it strays more than the tolerance from the
//! faces that replace it; an embedded mesh also splits every leaf whose
//! cone it could not make embedded. Internal to the adaptive mesher.

#include <cstdint>
#include <vector>

#include "engine/adaptive/collapse_embedded.h"
#include "engine/adaptive/collapse_fine_faces.h"
#include "engine/adaptive/index_fine_surface.h"
#include "engine/adaptive/place_leaf_vertices.h"
#include "engine/mesh/indexed_mesh.h"
#include "octree/octree.h"
#include "octree/parallel.h"

namespace isoray {

//! Per coarse leaf (PlaceLeafVerticesResult::leaves), 1 where it holds.
struct LeavesToSplit {
    //! The leaf's faces — its embedded cone, or for a plain mesh the
    //! polygons around its vertex (quads split as split_quads would) — and
    //! the exact surface inside it are farther apart than the tolerance
    //! (voxels), both ways: some exact surface point of the leaf
    //! (FineSurface::points of its fine cells: grid-edge crossings and fine
    //! vertices) is farther from every one of its triangles, or some point
    //! of a triangle may be farther from the finest trilinear surface
    //! (triangle_near_surface: upper bounds at samples, and the distance's
    //! Lipschitz bound between them). Plain meshes
    //! mark instead the coarsest leaves the failing leaf's faces reach, when
    //! they are coarser than it. All 0 when the tolerance is 0.
    std::vector<std::uint8_t> too_far;
    //! The leaf's cone is not embedded: its vertex lies within `margin` of
    //! the leaf's boundary once written as float32, or collapse_embedded
    //! found its rim broken. Always 0 for plain meshes.
    std::vector<std::uint8_t> unembedded;
    std::vector<std::uint8_t> folded;
};

//! The distance test of LeavesToSplit::too_far.
struct LeafDistanceParams {
    double tolerance = 0.0;  //!< voxels; 0: no test
    double isovalue = 0.0;   //!< field units
    ExecutionPolicy policy = ExecutionPolicy::Parallel;
};

//! Plain meshes: the folds of `collapsed` (the round's faces over the fine
//! mesh `fine`) and the leaves farther than `tolerance` (voxels) from
//! `surface`, or for whose sake a leaf around it is (the coarsest of those
//! its faces reach).
LeavesToSplit find_leaves_to_split(const OctreeGridSampler& grid,
                                   const FineSurface& surface,
                                   const octree::Octree& tree,
                                   const PlaceLeafVerticesResult& coarse,
                                   const CollapseFineFacesResult& collapsed,
                                   const IndexedMesh& fine,
                                   const LeafDistanceParams& distance);

//! Embedded meshes: the folds of `collapsed` (over the embedded fine mesh
//! `fine`), the unembedded cones (`margin` in finest cells) and the leaves
//! farther than `tolerance` (voxels) from `surface`.
LeavesToSplit find_leaves_to_split(const OctreeGridSampler& grid,
                                   const FineSurface& surface,
                                   const octree::Octree& tree,
                                   const PlaceLeafVerticesResult& coarse,
                                   const CollapseEmbeddedResult& collapsed,
                                   const IndexedMesh& fine, double margin,
                                   const LeafDistanceParams& distance);

}  // namespace isoray
