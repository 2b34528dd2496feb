#pragma once
//! \file
//! \brief Marching Cubes (Lorensen & Cline 1987) on the full sample grid: the
//! uniform baseline the adaptive extractor is compared against.
//!
//! Every cell of the grid (8 neighbouring samples) is classified by its corner
//! signs (positive iff value ≥ isovalue) and triangulated from
//! `marching_cubes_table()`, whose fixed ambiguous-face rule makes the mesh
//! crack-free. Output is indexed with shared vertices: one vertex per cut grid
//! edge, so a closed isosurface gives a closed mesh.
//!
//! **Vertex placement.** A grid edge between samples a (low end along its
//! axis) and b is cut iff exactly one of a, b is ≥ iso. Its vertex sits at
//! parameter t = (iso − a) / (b − a) ∈ [0, 1] from a, in world units
//! (`VolumeView::to_world`), computed in double. A sample equal to iso is
//! positive, so t = 0 (vertex on a sample) can occur and then several
//! vertices coincide and triangles may have zero area; nothing is merged.
//!
//! **Order (the same for any thread count).** Grid rows (j, k) are taken with
//! k slowest. Vertices: for each row, the cut edges owned by its samples
//! (sample (i, j, k) owns the edges towards i + 1, j + 1 and k + 1): first
//! the x-edges by increasing i, then the y-edges, then the z-edges.
//! Triangles: cells (i, j, k) with k slowest, i fastest, each cell's
//! triangles in table order.
//!
//! **Parallelism and memory.** Two passes over grid rows, TBB-parallel via
//! `octree/parallel.h`: count cut edges and triangles per row, exclusive-scan
//! the counts into offsets, then fill each row's disjoint range (no locks,
//! no hashing). Extra memory is a few counters per grid row plus the output;
//! samples are read in their native type, never widened into a copy.

#include <cstddef>

#include "engine/mesh/indexed_mesh.h"
#include "engine/volume/volume.h"
#include "octree/parallel.h"

namespace isoray {

struct MarchingCubesParams {
    double isovalue = 0.0;  //!< field units; samples ≥ isovalue are positive
    ExecutionPolicy policy = ExecutionPolicy::Parallel;
};

struct MarchingCubesStats {
    std::size_t active_cells = 0;  //!< cells with corners of both signs
    std::size_t vertices = 0;      //!< = cut grid edges (inside cells)
    std::size_t triangles = 0;
};

struct MarchingCubesResult {
    //! Triangles only, counter-clockwise seen from the negative side (normals
    //! point from value ≥ iso towards value < iso).
    IndexedMesh mesh;
    MarchingCubesStats stats;
};

//! \brief Extracts the isosurface `value = params.isovalue` of `volume`.
//!
//! A volume with fewer than 2 samples along some axis has no cells and gives
//! an empty mesh (zero stats), as does an isovalue outside the data range.
//! \pre samples are finite (see `check_finite`); a NaN sample counts as
//!      negative and would put NaN coordinates on its cut edges.
//! \throw InvalidInput for an invalid geometry (see `checked_sample_count`),
//!        null sample data, a non-finite isovalue, or more than 2³² − 1
//!        vertices (indices are 32-bit).
MarchingCubesResult marching_cubes(const VolumeView& volume,
                                   const MarchingCubesParams& params = {});

}  // namespace isoray
