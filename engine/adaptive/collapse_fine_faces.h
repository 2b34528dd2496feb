#pragma once
//! \file
//! \brief Stage 5 (adapt), step 4 of adaptive_contour.h for plain meshes:
//! every fine polygon with its vertices replaced by their leaf's vertex,
//! the dual contour over the octree's minimal edges. Internal to the
//! adaptive mesher.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/adaptive/index_fine_surface.h"
#include "engine/adaptive/place_leaf_vertices.h"
#include "engine/mesh/indexed_mesh.h"
#include "octree/octree.h"
#include "octree/parallel.h"

namespace isoray {

struct CollapseFineFacesParams {
    ExecutionPolicy policy = ExecutionPolicy::Parallel;
};

struct CollapseFineFacesStats {
    std::size_t collapsed_faces = 0;  //!< fewer than three vertices left
    //! A repeated non-adjacent vertex: impossible when the leaf rules hold;
    //! counted and dropped.
    std::size_t pinched_faces = 0;
};

struct CollapseFineFacesResult {
    //! Per fine vertex: its leaf (index into tree.leaves()), or the
    //! adaptive mesher's kNoLeaf for a box crossing.
    std::vector<std::uint32_t> leaf_of;
    //! Per fine vertex: the fine vertex that stands for it — its coarse
    //! leaf's representative, or itself.
    std::vector<std::uint32_t> rep;
    //! Fine vertex ids; a polygon keeps its vertices in order with runs of
    //! one vertex merged (cyclically).
    std::vector<std::array<std::uint32_t, 3>> triangles;
    std::vector<std::array<std::uint32_t, 4>> quads;
    CollapseFineFacesStats stats;
};

//! The faces of `fine` (the plain fine mesh `surface` indexes) over the
//! leaves of `tree`, with `coarse` the round's coarse leaves. `reuse`: the
//! last round's result, whose buffers (per fine vertex and per fine face,
//! on huge pages) are written again rather than allocated and touched anew.
CollapseFineFacesResult collapse_fine_faces(
    const FineSurface& surface, const IndexedMesh& fine,
    const octree::Octree& tree, const PlaceLeafVerticesResult& coarse,
    const CollapseFineFacesParams& params, CollapseFineFacesResult&& reuse = {});

}  // namespace isoray
