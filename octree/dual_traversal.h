#pragma once
//! \file
//! \brief Crack-free dual traversal: every minimal edge (and minimal face)
//! of an adaptive octree, exactly once, with the leaves around it.
//!
//! Implements the cell / face / edge recursion of Ju, Losasso, Schaefer and
//! Warren, "Dual Contouring of Hermite Data", SIGGRAPH 2002 (their
//! cellProc / faceProc / edgeProc), on the linear octree: a cell's children
//! are found by binary search inside the cell's contiguous leaf range, so no
//! node array is built.
//!
//! **Minimal edges.** The procedures stop at an edge when the four cells
//! around it are all leaves; the edge they share is the *minimal edge*: the
//! edge of the smallest (deepest) of the four, which is contained in an edge
//! or a face of each of the others. Every segment of the union of leaf edges
//! lies in exactly one minimal edge, which is why contouring over minimal
//! edges leaves no cracks between leaves of any level mix.
//!
//! **Where the edge sits on each leaf.** Unlike the uniform case, a leaf
//! may appear in two adjacent slots: then the minimal edge lies *inside one
//! of that leaf's faces*, not on its edges (the other side of the face is
//! finer); in dual contouring these edges give triangles instead of quads.
//! A leaf that appears in one slot only has the minimal edge on (a part of)
//! its own edge `slot_edge_index(axis, slot)`.
//!
//! **Boundary.** The traversal runs over the *padded tree*: cells of the
//! padding (children of leaf-bearing cells that lie outside the data box,
//! and the root's neighbours) are treated as empty leaves. Minimal edges are
//! reported whenever at least one slot holds a real leaf; the empty slots are
//! `std::nullopt` and `is_boundary()` is true. Interior edges (four real
//! leaves) are exactly those of Ju et al.; boundary edges are split where the
//! padding cells are, which is finer than strictly needed but keeps one rule.
//! A leaf that sticks out of the data box gets boundary edges outside it too:
//! clip them with `RootBox::dims_finest` if only the data box matters.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "octree/cell_key.h"
#include "octree/octree.h"

namespace isoray::octree {

//! Offsets of the four slots around an edge along `axis`, in the two other
//! axes ((axis+1)%3, (axis+2)%3): slot s is the quadrant (−,−), (+,−), (+,+),
//! (−,+) — counter-clockwise seen from +axis.
inline constexpr std::array<std::array<int, 2>, 4> kSlotQuadrant = {{
    {0, 0}, {1, 0}, {1, 1}, {0, 1},  //
}};

//! The edge (numbered as in `octree/cell_key.h`) of a leaf in `slot` that
//! runs along the minimal edge: the leaf's edge on the side facing the
//! line, i.e. offsets (1 − quadrant) on the two other axes.
constexpr int slot_edge_index(int axis, int slot) {
    return 4 * axis + (1 - kSlotQuadrant[slot][0]) +
           2 * (1 - kSlotQuadrant[slot][1]);
}

//! \brief One minimal edge and the leaves around it.
struct MinimalEdge {
    int axis = 0;  //!< 0 = x, 1 = y, 2 = z
    //! Low end, as a finest grid point (finest index space).
    IndexXyz begin_finest{0, 0, 0};
    std::uint32_t length_finest = 1;  //!< in finest cells
    int level = 0;  //!< level of the smallest cell around it (edge length
                    //!< = 2^(depth − level))
    //! Leaves in slot order (`kSlotQuadrant`); nullopt = padding.
    std::array<std::optional<LeafId>, 4> leaves;

    bool is_boundary() const {
        for (const auto& l : leaves)
            if (!l) return true;
        return false;
    }
    //! High end, as a finest grid point.
    IndexXyz end_finest() const {
        IndexXyz e = begin_finest;
        e[static_cast<std::size_t>(axis)] += length_finest;
        return e;
    }
};

//! \brief One minimal face (the face of the smaller of two face-adjacent
//! cells) and the leaves on its two sides.
struct MinimalFace {
    int axis = 0;  //!< normal axis
    //! Min corner of the square face, a finest grid point (its coordinate
    //! along `axis` is the plane).
    IndexXyz min_finest{0, 0, 0};
    std::uint32_t size_finest = 1;
    int level = 0;  //!< level of the smaller cell
    //! [0] on the low side along `axis`, [1] on the high side; nullopt =
    //! padding (a face on the boundary of the leaves).
    std::array<std::optional<LeafId>, 2> leaves;

    bool is_boundary() const { return !leaves[0] || !leaves[1]; }
};

using MinimalEdgeVisitor = std::function<void(const MinimalEdge&)>;
using MinimalFaceVisitor = std::function<void(const MinimalFace&)>;

//! \brief Calls `visit` once per minimal edge of `tree` (boundary ones
//! included, see the file comment), in a deterministic order (the
//! recursion order of Ju et al. 2002 from the root). Serial.
void for_each_minimal_edge(const Octree& tree, const MinimalEdgeVisitor& visit);

//! \brief Calls `visit` once per minimal face (boundary ones included),
//! deterministic order. Serial.
void for_each_minimal_face(const Octree& tree, const MinimalFaceVisitor& visit);

//! All minimal edges, in `for_each_minimal_edge` order.
std::vector<MinimalEdge> minimal_edges(const Octree& tree);

//! All minimal faces, in `for_each_minimal_face` order.
std::vector<MinimalFace> minimal_faces(const Octree& tree);

}  // namespace isoray::octree
