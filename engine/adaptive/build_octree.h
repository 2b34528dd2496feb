#pragma once
//! \file
//! \brief Stage 5 (adapt, docs/method.md), step 2 of adaptive_contour.h: the
//! octree whose leaves are as coarse as the surface allows — coarse where it is
//! a flat disk, finest where its topology is complex.
//!
//! The refinement works on the *fine surface*, the uniform exact dual mesh
//! (dual_contour, quads kept, vertex cells recorded): its vertices lie
//! exactly on the trilinear isosurface, one per surface piece per cell, and
//! it is the dual of the decomposition of the isosurface S by the grid —
//! every quad is a crossing of S with a grid edge, every mesh edge an arc of
//! S on a grid face, every vertex a disk of S in a cell. A coarse leaf K
//! replaces the vertices of its fine cells by one vertex, which keeps the
//! mesh's topology exactly when S ∩ K is one disk met by K's boundary like a
//! simple Marching Cubes cell. So a cell K is **subdivided** when any of
//! these holds (checked cheapest first; the named counters in
//! `BuildOctreeStats` say which one stopped it):
//! 0. `too_large`: K is larger than BuildOctreeParams::max_leaf_cells (only
//!    when a limit is set); `outside_box`: K is not inside
//!    BuildOctreeParams::coarsen_box (only when one is set);
//! 1. `complex_cells`: a fine cell in K is not *simple* — it has other than
//!    one vertex (several components, a tube, a loop crossing a face twice,
//!    all of which end at the finest level with the exact per-cell plan of
//!    plan_cell_vertices.h), a sample equal to the isovalue, or a face that
//!    is not a plain quad (box crossings, fill polygons of split neighbours);
//! 2. `outside_data`: K sticks out of the cell grid (no data there);
//! 3. `edge_crossings`: one of K's 12 edges changes sign more than once along
//!    its fine samples (the coarse corners would miss crossings);
//! 4. `face_crossings`: a face of K has 4 crossed edges (ambiguous at the
//!    coarse level) or no edge of K is crossed although S meets K (the
//!    surface would only touch K's faces inside, where no minimal edge sees
//!    it);
//! 5. `not_disk`: S ∩ K is not one disk: its fine vertices are not one
//!    connected piece, or χ(S ∩ K) = crossings − arcs + disks ≠ 1, counted
//!    on the fine mesh (quads with a vertex in K, mesh edges with an end in
//!    K, vertices in K). Connected with χ = 1 is a disk; with 3–4 its single
//!    boundary loop crosses each face of K at most once;
//! 6. `not_flat`: the fine faces of K's cells are not a height field: one
//!    faces against their summed normal. By bricks (a coarsen box), also
//!    when the exact surface points of the cells within half K's size
//!    around it (a window of twice K's size) are not all within tolerance
//!    / 2 of their least-squares plane: a brick cannot measure its seam
//!    leaves' final faces (find_leaves_to_split.h).
//!
//! The tolerance itself is not a rule here: the octree's rules decide only
//! where one disk can stand for the fine surface. How far the coarse faces
//! are from it is measured on the faces themselves, once they are made
//! (find_leaves_to_split.h: every exact surface point of a coarse leaf
//! within the tolerance of its faces), and a leaf that fails is split in
//! the next round (adaptive_contour.h, step 5).
//!
//! A tolerance ≤ 0 never merges cells that S meets, so the adaptive mesh is
//! then the uniform one. Cells S does not meet (no fine vertex) are never
//! split: empty space is one coarse leaf, however large, found by one
//! lookup in the Morton-sorted list of fine cells (a prefix table, then a
//! search within one bucket; the list plays the part of a min/max pyramid,
//! exactly per cell).

#include <cstddef>
#include <cstdint>
#include <Eigen/Core>
#include <span>
#include <vector>

#include "engine/mesh/indexed_mesh.h"
#include "engine/uniform/dual_contour.h"
#include "engine/volume/volume.h"
#include "octree/octree.h"
#include "octree/parallel.h"

namespace isoray {

// The fine mesh indexed by octree cell (index_fine_surface.h, internal).
struct FineSurface;

struct BuildOctreeParams {
    double isovalue = 0.0;   //!< field units
    double tolerance = 0.0;  //!< voxels; ≤ 0 keeps the surface finest
    bool close_boundary = false;  //!< as the fine mesh was built
    //! Cells that must be split (with every cell containing them), e.g.
    //! leaves whose coarse faces folded; any order.
    std::vector<octree::CellKey> force_split{};
    ExecutionPolicy policy = ExecutionPolicy::Parallel;
    //! Largest side (finest cells) of a leaf holding surface; 0: no limit.
    //! A bound on how far a leaf's rules look (a window of twice its size),
    //! for meshing by bricks.
    int max_leaf_cells = 0;
    //! Cells holding surface that are not inside this box (finest index
    //! space) are split: a brick's leaves decided from a copy of it with a
    //! halo, where the halo stays finest. Empty: no such box.
    octree::IndexBox coarsen_box{};
};

//! Why cells holding surface were split (rules of the file comment).
struct BuildOctreeStats {
    std::size_t predicate_calls = 0;
    std::size_t empty_cells = 0;  //!< no surface: kept whole
    std::size_t complex_cells = 0;
    std::size_t outside_data = 0;
    std::size_t edge_crossings = 0;
    std::size_t face_crossings = 0;
    std::size_t not_disk = 0;
    std::size_t not_flat = 0;
    std::size_t zero_tolerance = 0;
    //! Split by BuildOctreeParams::force_split, or as a leaf refine_octree
    //! was given.
    std::size_t forced = 0;
    //! Larger than BuildOctreeParams::max_leaf_cells.
    std::size_t too_large = 0;
    //! Not inside BuildOctreeParams::coarsen_box.
    std::size_t outside_box = 0;
    std::size_t leaves = 0;
    std::size_t coarse_surface_leaves = 0;  //!< level < depth, with surface
    std::vector<std::size_t> leaves_per_level;
};

struct BuildOctreeResult {
    octree::Octree tree;
    BuildOctreeStats stats;
};

//! Builds the adaptive octree over `surface` (see the file comment).
BuildOctreeResult build_octree(const VolumeView& volume,
                               const FineSurface& surface,
                               const IndexedMesh& fine_mesh,
                               const BuildOctreeParams& params);

//! \brief The tree build_octree would make with the leaves `split` added
//! to `params.force_split`, from `built` (made by build_octree or
//! refine_octree over the same surface and params): the leaves of `split`
//! (leaves of built.tree) are split and only the cells below them are
//! asked the rules. An adaptive mesher that splits folded leaves rebuilds
//! nothing else. Stats are built's plus the split leaves (as `forced`) and
//! the new cells' rules, so a cell above a split leaf keeps the rule that
//! first split it, where a build from scratch counts it forced.
//! \throw std::invalid_argument if a key of `split` is not a leaf of
//! built.tree.
BuildOctreeResult refine_octree(const VolumeView& volume,
                                const FineSurface& surface,
                                const IndexedMesh& fine_mesh,
                                BuildOctreeResult built,
                                std::span<const octree::CellKey> split,
                                const BuildOctreeParams& params);

}  // namespace isoray
