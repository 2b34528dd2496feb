#pragma once
// Internal: the uniform mesh the adaptive mesher coarsens, with the grid
// cell of every vertex and, for embedded meshes, the grid edge of every
// crossing. Not part of dual_contour's public result: only the adaptive
// stages (build_octree, collapse_embedded) read these.

#include <Eigen/Core>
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

//! Where a volume sits in a larger sample grid, for meshing one region of
//! that grid from a copy of its samples: the copy's sample (0, 0, 0) is the
//! grid's `offset`, and the mesh is written as the whole grid's mesh would
//! be — positions from the grid's integer sample indices (the copy's
//! geometry must be the grid's, origin included), crossings kept
//! `tie_depth` (the grid's; detail::float32_tie_depth) off their ends.
//! vertex_cell and vertex_edge stay in the copy's numbering; vertex_edge is
//! filled for plain meshes' box crossings too.
struct GridFrame {
    Eigen::Vector3i offset = Eigen::Vector3i::Zero();  //!< samples
    double tie_depth = 0;                              //!< cell units
};

//! dual_contour's mesh (bit-identical) with vertex_cell and vertex_edge;
//! with `frame`, the copy's mesh in the grid's frame (see GridFrame).
FineMesh dual_contour_with_cells(const VolumeView& volume, const DualContourParams& params,
                                 const GridFrame* frame = nullptr);

}  // namespace isoray::detail
