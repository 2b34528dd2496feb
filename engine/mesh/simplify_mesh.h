#pragma once
//! \file
//! \brief Stage 6 (simplify) of docs/method.md: fewer triangles within a
//! two-sided distance of the exact surface, every vertex still exact.
//!
//! Greedy edge collapse, cheapest first by Garland & Heckbert's quadric
//! error (SIGGRAPH 1997), on OpenMesh's half-edge mesh and addressable heap,
//! with every check below run only on the candidate at the top of the heap.
//! The merged vertex goes to the surface point that project_to_surface
//! (engine/cell/surface_distance.h) reaches from the edge point of least
//! summed quadric — a root of the cell's cubic along a ray — or, when that
//! fails a check, stays at the kept end; so every output vertex is an exact
//! point of the trilinear surface. A collapse is taken only if, measured
//! against the exact surface (never against the mesh it replaces, so errors
//! do not add up):
//! 1. surface → mesh: every reference point (the input's vertices: for the
//!    uniform mesher's output, every grid-edge crossing and cell vertex)
//!    stays within `tolerance` of the faces around the kept vertex. Each
//!    point is carried by the face it was last found nearest, as OpenMesh's
//!    Hausdorff module does.
//! 2. mesh → surface: every point of every new face is within `tolerance`
//!    of the trilinear surface (triangle_near_surface: upper bounds at
//!    samples and the distance's Lipschitz bound between them).
//! 3. no new face crosses any other face (triangles_intersect, exact), so
//!    an input without self-intersections stays without;
//! 4. no new face turns more than `max_normal_turn_degrees` from the face it
//!    replaces, or degenerates;
//! 5. the topology stays: OpenMesh's link condition, so a closed 2-manifold
//!    keeps its components and Euler characteristic;
//! 6. vertices on the mesh's boundary (a surface open on the volume's box)
//!    and on faces a half-edge structure cannot hold (non-manifold input)
//!    are kept, so seams between chunks and boxes stay as they were.
//!
//! Distances are in voxels (grid index units). Serial and deterministic:
//! the same input gives the same mesh, bit for bit.

#include <cstddef>
#include <functional>

#include "engine/mesh/indexed_mesh.h"
#include "engine/volume/volume.h"

namespace isoray {

struct SimplifyMeshParams {
    double isovalue = 0.0;   //!< field units, as the mesh was extracted at
    double tolerance = 0.5;  //!< voxels: the two-sided distance bound
    //! As the mesh was extracted: the field outside the volume is its
    //! minimum (the closed surface's caps lie there).
    bool close_boundary = false;
    //! Largest angle between a face's normal before and after a collapse.
    double max_normal_turn_degrees = 60.0;
    //! Called now and then with the fraction of the vertices removed out of
    //! the most that could be (0..1); may be empty.
    std::function<void(double)> progress{};
};

struct SimplifyMeshStats {
    std::size_t input_triangles = 0;
    std::size_t triangles = 0;
    std::size_t vertices = 0;
    std::size_t collapses = 0;
    //! Collapses whose merged vertex went to a new exact point (the rest
    //! kept one of the edge's ends).
    std::size_t placed_collapses = 0;
    //! Input faces a half-edge structure could not hold (a non-manifold
    //! edge or vertex, a repeated corner): added on copies of their
    //! vertices, which are kept.
    std::size_t faces_split_off = 0;
    //! Collapse candidates refused, by the first check of the file comment
    //! that failed (a candidate is asked again when its neighbourhood
    //! changes, so these count askings).
    std::size_t refused_normal = 0;
    std::size_t refused_surface_to_mesh = 0;
    std::size_t refused_mesh_to_surface = 0;
    std::size_t refused_crossing = 0;
    double seconds = 0;  //!< wall time (steady clock), for benchmarks
};

struct SimplifyMeshResult {
    //! Triangles; vertices in the order of the input vertices they came
    //! from, at the input's coordinates unless placed anew.
    IndexedMesh mesh;
    SimplifyMeshStats stats;
};

//! Simplifies `mesh` (world coordinates of `volume`; quads are split as
//! split_quads would) within `params.tolerance` of the surface
//! `value = params.isovalue` of `volume`. An empty mesh gives an empty mesh.
//! \throw InvalidInput for a negative or non-finite tolerance, or a vertex
//! index out of range.
SimplifyMeshResult simplify_mesh(const VolumeView& volume, const IndexedMesh& mesh,
                                 const SimplifyMeshParams& params);

}  // namespace isoray
