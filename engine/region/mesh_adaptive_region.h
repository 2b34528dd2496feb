#pragma once
//! \file
//! \brief Adaptive region meshing: any box of the grid's cells meshed by the
//! adaptive mesher brick by brick, never holding a whole fine mesh
//! (docs/regions.md, "Adaptive regions").
//!
//! Phase 1 (decide_brick_leaves.h) gives every brick its coarse leaves
//! and their vertices from the brick's samples and a halo. Phase 2 meshes a
//! brick from a copy of it with the same halo: the fine meshes, one octree
//! whose leaves are the coarse leaves of every brick the copy reaches (and
//! finest cells elsewhere), the adaptive mesher's collapse of the fine
//! faces onto it, and of the collapsed faces those the brick owns. A
//! collapsed face's owner is the componentwise maximum of its vertices'
//! cells or edge origins, as for the uniform mesh (a coarse vertex counts
//! at its leaf's representative fine vertex, whose key it takes). So the
//! meshes of any partition of the grid into boxes stitch (stitch_regions)
//! into the whole grid's: the same bits and faces, whatever the boxes.

#include <optional>
#include <span>

#include "engine/region/decide_brick_leaves.h"
#include "engine/region/mesh_region.h"
#include "engine/volume/sample_source.h"

namespace isoray {

//! The adaptive mesh of the faces owned by `cells` (docs/regions.md),
//! with its vertices' global keys; `padding` as in mesh_region.
//! \throw InvalidInput as decide_brick_leaves, or for a box leaving the
//! grid.
RegionMesh mesh_region(const SampleSource& source, const CellBox& cells,
                       const AdaptiveRegionParams& params,
                       std::optional<double> padding = std::nullopt);

namespace detail {

//! Phase 2 over one copy: the faces owned by `owned` of the adaptive mesh
//! over the cells `copy` — whose low corner is on the grid's lattice of
//! kBrickHalo-cell blocks, and which holds `owned` with kBrickHalo cells
//! around it clipped to the grid — with coarse leaves `leaves` (at least
//! every brick leaf inside `copy`; those outside are ignored).
//! \throw std::logic_error if `copy` is not on the lattice or a leaf's
//! cells hold no surface.
//! `fine`: the copy's fine meshes, taken from it when there, else computed
//! and stored in it (null: neither).
struct BrickFine;
RegionMesh collapse_region(const SampleSource& source, const CellBox& copy,
                           const CellBox& owned, std::span<const BrickLeaf> leaves,
                           const AdaptiveRegionParams& params,
                           std::optional<double> padding, BrickFine* fine = nullptr);

}  // namespace detail
}  // namespace isoray
