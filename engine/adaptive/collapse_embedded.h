#pragma once
//! \file
//! \brief Stage 5 (adapt), step 4 of adaptive_contour.h for embedded meshes:
//! the uniform embedded mesh collapsed onto the octree's leaves, so that every
//! face of a coarse leaf is a cone from its vertex to a chord on the leaf's
//! boundary (docs/self-intersections.md, "Adaptive meshes").
//!
//! The fine embedded mesh is cones too: each fine face's contour segment
//! is a chord between the crossings on two of its edges, and each cell's
//! vertex X gives the triangle (X, chord) — or, where two finest cells meet,
//! a diamond of both vertices and the chord. Collapsing onto leaves:
//! - a cell vertex in a coarse leaf K becomes K's vertex; a crossing on a
//!   grid edge inside K (its four cells all in K) too;
//! - a crossing inside the face between two leaves (its four cells in two
//!   leaves, two and two) becomes one end of its contour path across that
//!   face piece (the face of the smaller leaf): the path's crossings on the
//!   piece's border, the minimal edges, are kept, and those inside it go to
//!   the smaller-numbered end, so the piece's chords become one chord;
//! - a crossing on a minimal edge (three or four leaves around it, or a
//!   leaf's edge on the volume's box) is kept, as is every vertex of a
//!   finest leaf;
//! - a fine face inside one leaf vanishes; a diamond between two finest
//!   leaves is kept as it is; one between leaves of which one is coarse
//!   splits along its chord.
//!
//! Why the result is embedded, given the leaf rules of build_octree.h: a
//! face piece next to a coarse leaf has at most two crossings on its border
//! (each leaf edge changes sign at most once), so its chord lies inside it
//! but for its ends; K's chords form one closed polygon on K's boundary
//! (S ∩ K is a disk), and K's vertex lies strictly inside K, so K's cone
//! meets the boundary only in that polygon and no two of its triangles
//! meet but at the vertex and their shared sides; the cones of two leaves
//! lie in the two leaves' boxes and meet only in chords and crossings both
//! use. Leaves for which the check here finds otherwise (a rim that is not
//! one cycle, a collapsed face of a kind the rules exclude) are reported,
//! for the caller to split.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/mesh/indexed_mesh.h"
#include "octree/octree.h"
#include "octree/parallel.h"

namespace isoray {

struct CollapseEmbeddedParams {
    ExecutionPolicy policy = ExecutionPolicy::Parallel;
};

struct CollapseEmbeddedStats {
    std::size_t collapsed_faces = 0;   //!< fine faces inside a leaf, or
                                       //!< whose chord collapsed
    std::size_t face_points = 0;       //!< crossings inside face pieces
    std::size_t chord_splits = 0;      //!< diamonds split at a coarse leaf
    //! Coarse leaves whose collapsed faces break the construction (see the
    //! file comment): 0 when the leaf rules hold; reported in `bad_leaves`.
    std::size_t broken_leaves = 0;
};

struct CollapseEmbeddedResult {
    std::vector<std::array<std::uint32_t, 3>> triangles;  //!< fine vertex ids
    std::vector<std::array<std::uint32_t, 4>> quads;
    //! Per fine vertex: the fine vertex it became (itself if kept).
    std::vector<std::uint32_t> rep;
    //! Per fine vertex: its leaf (a cell vertex), else kNoCollapseLeaf.
    std::vector<std::uint32_t> leaf_of;
    //! Per leaf: its vertex (the smallest fine vertex id of its cells'),
    //! for the leaves marked coarse; kNoCollapseLeaf otherwise.
    std::vector<std::uint32_t> leaf_vertex;
    //! The rim of every coarse leaf: (leaf, p, q) per cone triangle
    //! (vertex, p, q), sorted.
    std::vector<std::array<std::uint32_t, 3>> rim;
    //! Leaves (indices into tree.leaves()) to split, sorted.
    std::vector<std::uint32_t> bad_leaves;
    CollapseEmbeddedStats stats;
};

inline constexpr std::uint32_t kNoCollapseLeaf = 0xffffffffu;

//! Collapses `fine` (detail::dual_contour_with_cells with embedded and
//! FaceKind::Quads; `vertex_cell`, `vertex_edge` its result's) onto the
//! leaves of `tree` (over the same cell grid). `coarse[l]` is 1 for the
//! leaves above the finest level that hold surface: each gets one vertex
//! (result's leaf_vertex, whose position the caller replaces).
CollapseEmbeddedResult collapse_embedded(
    const octree::Octree& tree, const IndexedMesh& fine,
    std::span<const std::int64_t> vertex_cell,
    std::span<const std::int64_t> vertex_edge,
    std::span<const std::uint8_t> coarse,
    const CollapseEmbeddedParams& params);

//! Where each leaf's entries start in `c.rim` (sorted by leaf): leaf l's
//! cone triangles are rim[offsets[l], offsets[l + 1]) (leaf_count + 1
//! entries; count, then prefix sum).
inline std::vector<std::uint32_t> rim_offsets(const CollapseEmbeddedResult& c,
                                              std::size_t leaf_count) {
    std::vector<std::uint32_t> begin(leaf_count + 1, 0);
    for (const auto& r : c.rim) ++begin[r[0] + 1];
    for (std::size_t l = 0; l < leaf_count; ++l) begin[l + 1] += begin[l];
    return begin;
}

}  // namespace isoray
