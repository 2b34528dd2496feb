#pragma once
//! \file
//! \brief Stage 5 (adapt), step 5 of adaptive_contour.h: the coarse leaves
//! a round's mesh asks to split. A fold is a coarse vertex one of whose
//! faces faces against its leaf's surface normal; an embedded mesh also
//! splits every leaf whose cone it could not make embedded. Internal to the
//! adaptive mesher.

#include <cstdint>
#include <vector>

#include "engine/adaptive/collapse_embedded.h"
#include "engine/adaptive/collapse_fine_faces.h"
#include "engine/adaptive/index_fine_surface.h"
#include "engine/adaptive/place_leaf_vertices.h"
#include "engine/mesh/indexed_mesh.h"
#include "octree/octree.h"

namespace isoray {

//! Per coarse leaf (PlaceLeafVerticesResult::leaves), 1 where it holds.
struct LeavesToSplit {
    //! The leaf's cone is not embedded: its vertex lies within `margin` of
    //! the leaf's boundary once written as float32, or collapse_embedded
    //! found its rim broken. Always 0 for plain meshes.
    std::vector<std::uint8_t> unembedded;
    std::vector<std::uint8_t> folded;
};

//! Plain meshes: the folds of `collapsed` (the round's faces over the fine
//! mesh `fine`).
LeavesToSplit find_leaves_to_split(const OctreeGridSampler& grid,
                                   const PlaceLeafVerticesResult& coarse,
                                   const CollapseFineFacesResult& collapsed,
                                   const IndexedMesh& fine);

//! Embedded meshes: the folds of `collapsed` (over the embedded fine mesh
//! `fine`) and the unembedded cones; `margin` in finest cells.
LeavesToSplit find_leaves_to_split(const OctreeGridSampler& grid,
                                   const octree::Octree& tree,
                                   const PlaceLeafVerticesResult& coarse,
                                   const CollapseEmbeddedResult& collapsed,
                                   const IndexedMesh& fine, double margin);

}  // namespace isoray
