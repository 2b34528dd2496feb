#pragma once
// Internal: the uniform mesh the adaptive mesher coarsens, with the grid
// cell of every vertex and, for embedded meshes, the grid edge of every
// crossing. Not part of dual_contour's public result: only the adaptive
// stages (build_octree, collapse_embedded) read these.

#include <cstdint>
#include <vector>

#include "engine/uniform/dual_contour.h"

namespace isoray::detail {

//! FineMesh::vertex_cell of a crossing on the volume's box.
inline constexpr std::int64_t kNoCell = -1;
//! FineMesh::vertex_edge of a cell's vertex.
inline constexpr std::int64_t kNoEdge = -1;

struct FineMesh : DualContourResult {
    //! Per vertex, the cell it belongs to, as (i − lo) + n_x·((j − lo) +
    //! n_y·(k − lo)) over the cell grid (n = dims − 1 cells per axis and
    //! lo = 0; with close_boundary n = dims + 1 and lo = −1), or kNoCell for
    //! a box crossing.
    std::vector<std::int64_t> vertex_cell;
    //! Embedded meshes: per vertex that is a crossing (of an interior cut
    //! edge, or on the box), its grid edge as ((z·(n_y + 1) + y)·(n_x + 1) +
    //! x)·3 + axis for the edge from grid point (x, y, z) = (i − lo, j − lo,
    //! k − lo) along `axis` (n and lo as for vertex_cell); kNoEdge for a
    //! cell's vertex. Empty for plain meshes.
    std::vector<std::int64_t> vertex_edge;
};

//! dual_contour's mesh (bit-identical) with vertex_cell and vertex_edge.
FineMesh dual_contour_with_cells(const VolumeView& volume, const DualContourParams& params);

}  // namespace isoray::detail
