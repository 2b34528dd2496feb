#pragma once
//! \file
//! \brief The Marching Cubes case table, generated from the cube definition
//! in `engine/cell/cube.h` (no hand-typed rows).
//!
//! **Structure (Lorensen & Cline 1987, "Marching Cubes: A High Resolution 3D
//! Surface Construction Algorithm").** A cell's 8 corner signs form an 8-bit
//! case index, bit c set iff corner c is positive (value ≥ iso), so there are
//! 256 cases. An edge is *cut* iff its two corners differ in sign; each case
//! lists triangles whose vertices are cut edges (the extractor places one
//! vertex per cut edge). Lorensen and Cline reduced the 256 cases to 15 by
//! rotation and complement symmetry and typed those in; complementing flips
//! the choice made on ambiguous faces, which is why their table leaves holes
//! between some neighbouring cells (Dürst 1988). This table is built per
//! case instead, so no symmetry is assumed.
//!
//! **Construction.** For each case:
//! 1. On each of the 6 faces, join the face's cut edges into segments: 0 or
//!    2 cut edges give 0 or 1 segment. 4 cut edges (an *ambiguous* face:
//!    diagonal corners share a sign, adjacent ones differ) give 2 segments by
//!    the fixed rule **"positive corners are separated"**: each segment cuts
//!    off one positive corner, and the negative region is connected across
//!    the face. The rule reads only the face's own 4 corner signs, so the two
//!    cells sharing a face always choose the same segments and the mesh has no
//!    cracks. It is not the asymptotic decider (Nielson & Hamann 1991), so on
//!    ambiguous faces the topology may differ from the trilinear interpolant
//!    (the price of a pure table lookup), and interior ambiguities
//!    (Chernyaev's tunnels) are not modelled.
//! 2. Orient each segment so that, seen from outside the cell, the positive
//!    side lies to its right. With the face's outward normal this makes the
//!    triangles counter-clockwise seen from the negative side (normals from
//!    positive to negative, the `IndexedMesh` convention), and a face shared by
//!    two cells is traversed in opposite directions by them.
//! 3. Every cut edge lies on exactly 2 faces and so ends one segment and
//!    starts another: the segments chain into closed loops (polygons over
//!    cut edges). Loops start at their smallest edge id and are listed in
//!    order of that id.
//! 4. Triangulate each loop into (size − 2) triangles as a fan from one loop
//!    position (the apex), using the first apex none of whose diagonals joins
//!    two cut edges of one face: such a chord would lie in the cell face
//!    instead of crossing the cell. Loops have 3 to 7 edges; a qualifying
//!    apex always exists (the builder throws otherwise), and it is loop
//!    position 0, 1 or 2.
//!
//! Edge ids are those of `cube::kEdgeCorners`; triangles use edge ids as
//! vertex labels.

#include <array>
#include <cstdint>

#include "engine/cell/cube.h"

namespace isoray {

//! Most triangles in any case (12 cut edges minus 2 per loop, maximised over
//! the 256 cases; the table builder checks it is attained and not exceeded).
inline constexpr int kMcMaxTriangles = 5;
//! Most loops in any case (4: a corner cut off at each corner of one parity).
inline constexpr int kMcMaxLoops = 4;

//! One of the 256 cases.
struct McCase {
    //! Bit e set iff edge e is cut.
    std::uint16_t cut_edges = 0;
    std::uint8_t n_loops = 0;
    //! Loop l occupies loop_edges[loop_begin[l] .. loop_begin[l + 1]).
    std::array<std::uint8_t, kMcMaxLoops + 1> loop_begin{};
    //! The loops' edge ids, oriented (see the file comment), concatenated;
    //! every cut edge appears exactly once.
    std::array<std::int8_t, 12> loop_edges{};
    std::uint8_t n_triangles = 0;
    //! Triangles as edge-id triples, counter-clockwise seen from the negative
    //! side; entries past n_triangles are -1.
    std::array<std::array<std::int8_t, 3>, kMcMaxTriangles> triangles{};
};

//! The table, indexed by `cube::SignCase` (bit c set iff corner c ≥ iso).
//! Built on first use (thread-safe), then immutable.
const std::array<McCase, 256>& marching_cubes_table();

}  // namespace isoray
