#pragma once
//! \file
//! \brief Meshing one box of a sample grid's cells so that the meshes of
//! any partition of the grid into boxes, stitched by their vertex keys, are
//! exactly the whole grid's mesh: the unit of work for chunks, edits and
//! volumes meshed piece by piece (docs/regions.md). Uniform exact dual
//! contouring (dual_contour.h), every option of DualContourParams.
//!
//! **Cells.** Cell (i, j, k) spans samples i..i+1, j..j+1, k..k+1. The
//! grid's cells are [0, dims − 1) per axis, or [−1, dims) with
//! close_boundary, whose cells at −1 and dims − 1 reach the padding layer
//! of the grid's smallest sample (cell_grid).
//!
//! **Faces.** Every face of the whole mesh has one *owner cell*: the
//! componentwise maximum, over its vertices, of the vertex's cell (a cell's
//! vertex) or of its edge's first sample (a crossing on a grid edge),
//! clamped to the grid's last cell (a crossing on the grid's high box). A
//! region's mesh is the faces whose owner is in its box. A face's vertices
//! lie in cells within one of its owner, so the region is meshed from its
//! samples plus one layer of cells around it (the halo), and each cell's
//! vertices depend on that cell's samples alone.
//!
//! **Vertex keys** (RegionMesh::vertex_key), the same in every region that
//! has the vertex:
//! - a cell's vertex: 2·(32·c + r), c = (i − lo) + n_x·((j − lo) +
//!   n_y·(k − lo)) the cell's index over cell_grid (lo = −1 with
//!   close_boundary, else 0; n its cells per axis) and r its rank among the
//!   cell's vertices;
//! - a crossing on a grid edge (embedded meshes' edge points, crossings on
//!   the grid's box): 2·e + 1, e = ((z·(n_y + 1) + y)·(n_x + 1) + x)·3 + a
//!   for the edge from sample (x, y, z) − lo along axis a.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "engine/mesh/indexed_mesh.h"
#include "engine/uniform/dual_contour.h"
#include "engine/volume/sample_source.h"
#include "engine/volume/volume.h"

namespace isoray {

//! Cells [lo, hi) per axis, in the grid's cell coordinates (see the file
//! comment).
struct CellBox {
    Eigen::Vector3i lo = Eigen::Vector3i::Zero();
    Eigen::Vector3i hi = Eigen::Vector3i::Zero();

    bool empty() const { return (hi.array() <= lo.array()).any(); }
    bool contains(const Eigen::Vector3i& c) const {
        return (c.array() >= lo.array()).all() && (c.array() < hi.array()).all();
    }
};

//! Every cell of the grid: [0, dims − 1), or [−1, dims) with close_boundary.
CellBox cell_grid(const VolumeGeometry& geometry, bool close_boundary);

struct MeshRegionStats {
    std::size_t samples_read = 0;  //!< the box with its halo
    //! Adaptive regions: coarse leaves of the box whose collapsed faces
    //! break the embedded construction (collapse_embedded.h); 0 when the
    //! leaf rules hold, so tests assert it.
    std::size_t broken_leaves = 0;
    std::size_t vertices = 0;
    std::size_t triangles = 0;
    std::size_t quads = 0;
    //! Wall time (seconds) of mesh_region's steps over bricks (adaptive
    //! regions): deciding the bricks' leaves, meshing their faces, stitching.
    struct Seconds {
        double leaves = 0;
        double faces = 0;
        double stitch = 0;
    } seconds;
};

struct RegionMesh {
    IndexedMesh mesh;  //!< world units, as in the whole grid's mesh
    //! Per vertex: its key (file comment); unique within a mesh.
    std::vector<std::uint64_t> vertex_key;
    MeshRegionStats stats;
};

//! The faces owned by the cells of `cells` (inside cell_grid), with the
//! vertices they use, each bit-identical to the whole grid's mesh. An empty
//! box or one the surface misses gives an empty mesh. `padding`: with
//! close_boundary, the grid's smallest sample when the caller knows it
//! (else source.value_range() is asked).
//! \throw InvalidInput if `cells` leaves cell_grid, or as dual_contour.
RegionMesh mesh_region(const SampleSource& source, const CellBox& cells,
                       const DualContourParams& params,
                       std::optional<double> padding = std::nullopt);

//! The grid coordinates a vertex key names on a grid whose cells are
//! `grid` (file comment): the cell of a cell's vertex, the first sample of
//! an edge's crossing — the coordinates that decide the owners of the faces
//! around it.
Eigen::Vector3i key_position(std::uint64_t key, const CellBox& grid);

//! The union of `regions` with vertices merged by key, in key order; faces
//! in the order of the regions, then of their faces.
//! \throw std::logic_error if one key has two positions (the regions are
//! not of one grid and one set of params).
RegionMesh stitch_regions(std::span<const RegionMesh> regions);

//! The same, releasing each region once read (they are left empty): the
//! peak holds the output and what is left of the regions.
RegionMesh stitch_regions(std::vector<RegionMesh>&& regions);

}  // namespace isoray
