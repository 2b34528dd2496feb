#pragma once
//! \file
//! \brief Adaptive octree dual contouring with exact ray-intersection
//! vertices: coarse leaves where the surface is a flat disk, the finest
//! level's exact per-cell topology where it is complex, crack-free across
//! any mix of levels (Sreevalsan-Nair, Linsen & Hamann, GRAPP 2006 / JVRB
//! 2007, which claims the extension to adaptive grids; octree connection
//! after Ju, Losasso, Schaefer & Warren, SIGGRAPH 2002).
//!
//! Stage 5 (adapt) of docs/method.md, in these steps:
//! 1. The uniform exact dual mesh (dual_contour's, plain, quads kept, with
//!    vertex cells: detail::dual_contour_with_cells) — the fine surface; see build_octree.h for why it is
//!    the right reference for topology. An embedded mesh (the default) also
//!    takes the uniform embedded mesh, whose faces it collapses.
//! 2. build_octree: leaves as coarse as the topology rules and the
//!    tolerance allow.
//! 3. place_leaf_vertices: one vertex per coarse leaf holding surface, by
//!    ray intersection with the **finest piecewise-trilinear field**,
//!    walking the fine cells a ray crosses and solving each fine cell's
//!    cubic (solve_cubic), so the point is on the surface (|f − iso| within
//!    the solver's bound) and inside the leaf:
//!    - `Diagonal` (the paper's rays): the leaf's four main diagonals, each
//!      the chain of the diagonals of the fine cells it crosses (end signs
//!      from the corner samples); of all crossings the one nearest the mean
//!      q of the leaf's fine vertices is kept;
//!    - `Projected` (default): the line through q along the leaf's surface
//!      normal (sum of its fine faces' area vectors), clipped to the leaf;
//!      the root nearest q. It keeps the vertex near the middle of its patch,
//!      which matters for triangle shape and self-intersections; if it meets
//!      no surface the diagonals are used (`projected_fallbacks`).
//!    If no ray meets the surface, the fine vertex nearest q — itself a ray
//!    point of its fine cell — is used (`vertex_fallbacks`). Finest leaves
//!    keep their fine vertices (several per cell where the topology needs
//!    them), placed by the same mode.
//! 4. Faces.
//!    - Embedded (collapse_embedded.h): every coarse leaf's faces are a cone
//!      from its vertex to the chords of the contour on its boundary (one
//!      per face piece, between crossings on minimal edges); finest leaves
//!      keep the uniform embedded mesh's faces; diamonds between a finest
//!      and a coarse leaf split along their chord. No two faces cross.
//!      Each coarse vertex then moves along its leaf's surface to where its
//!      cone's triangles are best (fit_leaf_cones); the step 3 point is
//!      kept for later rounds.
//!    - Plain (`embedded = false`, collapse_fine_faces.h): every fine
//!      polygon with its vertices replaced by their leaf's vertex; polygons
//!      that collapse to fewer than three vertices vanish. This is the dual contour over the octree's
//!      minimal edges: a fine crossing inside a coarse leaf, or inside the
//!      face between two leaves, collapses; one on a minimal edge becomes
//!      the polygon of the (three or four) leaves around it, so leaves of
//!      any size share vertices and there are no T-junctions or cracks
//!      (tested against for_each_minimal_edge). A leaf with several vertices
//!      owns each crossing by the fine plan.
//!    Both are crack-free across any mix of levels.
//! 5. find_leaves_to_split: a coarse vertex one of whose faces faces
//!    against the leaf's surface normal (a fold) has its leaf split
//!    (refine_octree: only the cells below it are asked the rules again,
//!    the tree a rebuild with those leaves forced would give) and steps 3–4 are redone, until there is
//!    none (at most 8 rounds). An embedded mesh also splits, in as many
//!    rounds as it takes, every leaf whose cone step 4 could not make
//!    embedded: a vertex within float32 reach of its leaf's boundary, or a
//!    rim that is not one cycle (the leaf rules exclude it; none seen).
//! 6. The output: the vertices the last round's faces use, in fine order;
//!    triangles mode splits the remaining quads by split_quads.
//!
//! With tolerance 0 no surface cell is coarse and the result is the
//! uniform mesh (plain: bit for bit; embedded: bit for bit in quads, the
//! same triangles in another order in triangles). Output is deterministic
//! for any thread count.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/adaptive/build_octree.h"
#include "engine/uniform/dual_contour.h"
#include "engine/mesh/indexed_mesh.h"
#include "engine/cell/place_points.h"
#include "engine/volume/volume.h"
#include "octree/octree.h"
#include "octree/parallel.h"

namespace isoray {

struct AdaptiveContourParams {
    double isovalue = 0.0;   //!< field units; value ≥ iso is positive
    double tolerance = 0.5;  //!< voxels: two-sided distance bound (see
                             //!< build_octree.h for the estimate)
    PlacementMode placement = PlacementMode::Projected;  //!< every leaf
    FaceKind faces = FaceKind::Triangles;
    bool close_boundary = false;  //!< as in DualContourParams
    //! An embedded mesh (the default; collapse_embedded.h): the uniform
    //! embedded mesh collapsed onto the leaves, every coarse leaf a cone
    //! from its vertex to chords on its boundary, so no two faces cross.
    //! False: the plain dual mesh collapsed (steps 4–5 of the file comment).
    bool embedded = true;
    ExecutionPolicy policy = ExecutionPolicy::Parallel;
    //! Largest side of a coarse leaf, finest cells (BuildOctreeParams); 0:
    //! no limit.
    int max_leaf_cells = 0;
};

struct AdaptiveContourStats {
    DualContourStats fine;      //!< the uniform mesh of step 1
    //! Over all rounds: the first build's counts plus each refinement's
    //! (see refine_octree).
    BuildOctreeStats octree;
    std::size_t coarse_vertices = 0;
    std::size_t diagonal_crossings = 0;  //!< found on coarse diagonals
    std::size_t vertex_fallbacks = 0;    //!< see step 3
    //! Projected placement: leaves whose normal ray met no surface and took
    //! the diagonal point.
    std::size_t projected_fallbacks = 0;
    std::size_t collapsed_faces = 0;     //!< fine faces inside leaves
    //! Remapped polygons with a repeated non-adjacent vertex: impossible
    //! when the leaf rules hold; counted (and dropped) so tests assert 0.
    std::size_t pinched_faces = 0;
    //! Coarse leaves split because a face around their vertex faced against
    //! their surface normal (a fold), over all rounds, and the octree builds
    //! that took (1 = no fold). `folded_leaves`: folds left after the last
    //! round (tested to be 0).
    std::size_t refined_folds = 0;
    int rounds = 0;
    std::size_t folded_leaves = 0;
    //! Embedded meshes: the collapse's counts (last round), and coarse
    //! leaves split because their cone would not be embedded (a vertex
    //! closer to the leaf's boundary than float32 rounding resolves, or a
    //! rim that is not one cycle), over all rounds. Such leaves are split
    //! until none is left (the finest level has none), whatever the
    //! round limit for folds.
    std::size_t face_points = 0;
    std::size_t chord_splits = 0;
    std::size_t refined_unembedded = 0;
    //! Coarse leaves split because an exact surface point inside them lay
    //! farther than the tolerance from their faces (find_leaves_to_split.h),
    //! over all rounds; split until none is left, like unembedded ones.
    std::size_t refined_too_far = 0;
    //! Embedded meshes, last round: coarse leaves whose cone vertex moved
    //! to a point of the leaf's surface with a better cone (the uniform
    //! mesher's cone fit over a leaf; docs/self-intersections.md).
    std::size_t cone_refits = 0;
    std::size_t vertices = 0;
    std::size_t triangles = 0;
    std::size_t quads = 0;
    //! Wall time of each step of the file comment (steady clock), seconds:
    //! for benchmarks' per-stage counters, never for tests.
    struct Seconds {
        double fine_mesh = 0;    //!< step 1
        double build_octree = 0;  //!< step 2 and the refinements of step
                                  //!< 5, with indexing the fine mesh
        double place = 0;        //!< step 3
        double connect = 0;      //!< steps 4–5
    } seconds;
};

//! Output vertex that is a crossing on a grid edge (a box crossing, or in
//! an embedded mesh any edge crossing): in no leaf.
inline constexpr std::uint32_t kNoLeaf = 0xffffffffu;

struct AdaptiveContourResult {
    IndexedMesh mesh;
    AdaptiveContourStats stats;
    octree::Octree tree;  //!< over the cell grid (padded with close_boundary)
    int lo = 0;           //!< octree index x = sample index i − lo
    //! Per output vertex: its leaf (index into tree.leaves()), or kNoLeaf.
    std::vector<std::uint32_t> vertex_leaf;
};

//! \throw InvalidInput as dual_contour, and for a negative or non-finite
//! tolerance.
AdaptiveContourResult adaptive_contour(const VolumeView& volume,
                                       const AdaptiveContourParams& params);

}  // namespace isoray
