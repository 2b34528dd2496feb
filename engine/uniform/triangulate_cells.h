#pragma once
//! \file
//! \brief Stage (experimental, issue 19): an exact dual mesh whose every
//! triangle lies in one cell, so that it cannot cross itself.
//!
//! The dual mesher's quads and fans span several cells, and faces of nearby
//! cells can cross. Here every cell's piece of the surface is a *cone*:
//! from the cell's vertex (its loop's point, exactly on the trilinear
//! surface, strictly inside the cell) to the loop's *rim* on the cell's
//! faces: the crossing of each cut edge (exact: f is linear along a grid
//! edge) and, between two consecutive crossings, a point on the face.
//!
//! Why that is embedded: a ray from a point strictly inside a convex cell
//! leaves it through exactly one boundary point. Two cone triangles with
//! the same apex that met beyond it would give two rim segments through one
//! boundary point, so a simple rim gives an embedded cone. Triangles of
//! different cells meet only on the shared face, where both sides use the
//! same rim segments, or at a shared edge crossing.
//!
//! The face point between two consecutive crossings is either
//! - *virtual*: where the segment joining the vertices of the two cells that
//!   share the face crosses it, when that lies strictly inside the face; the
//!   two cells' cone triangles on the segment's halves then form the single
//!   triangle (vertex, vertex, edge crossing), so a quad of the usual dual
//!   mesh becomes the fan of four triangles around its edge's crossing; or
//! - *real*: a point of the face's contour (the bilinear curve) on the
//!   perpendicular bisector of the two crossings: always on a face whose
//!   contour has two arcs (the two arcs of a hyperbola bound disjoint convex
//!   sets, so their rims cannot cross), and where the virtual one falls
//!   outside the face.
//!
//! Not covered yet (counted in the stats, see docs/self-intersections.md):
//! components with two or more loops (tunnels) leave their cells out, and
//! the cones of two components in one cell are not checked against each
//! other. Serial, hash-map based: a prototype to measure the construction,
//! not the production path.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/mesh/indexed_mesh.h"
#include "engine/cell/place_points.h"
#include "engine/volume/volume.h"

namespace isoray {

struct TriangulateCellsParams {
    double isovalue = 0.0;  //!< field units; value ≥ iso is positive
    PlacementMode placement = PlacementMode::Projected;
};

struct TriangulateCellsStats {
    std::size_t cell_vertices = 0;
    std::size_t edge_points = 0;
    std::size_t face_points = 0;          //!< real face points
    std::size_t virtual_face_points = 0;  //!< face segments meshed without one
    //! Cells left out: they hold a component with several loops.
    std::size_t tunnel_cells = 0;
    //! Real face points whose rim crosses the face's other rim or leaves the
    //! face (the construction's precondition fails there).
    std::size_t face_point_failures = 0;
    //! Cell vertices closer than 1e-9 (cell units) to their cell's boundary.
    std::size_t shallow_vertices = 0;
};

struct TriangulateCellsResult {
    IndexedMesh mesh;
    TriangulateCellsStats stats;
    //! Per vertex: its cell's linear index for cell vertices, -1 for edge
    //! and face points.
    std::vector<std::int64_t> vertex_cell;
};

TriangulateCellsResult triangulate_cells(const VolumeView& volume,
                                         const TriangulateCellsParams& params);

}  // namespace isoray
