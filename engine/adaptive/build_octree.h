#pragma once
//! \file
//! \brief Stage 1 of the adaptive mesher: the octree whose leaves are as
//! coarse as the surface allows — coarse where it is a flat disk, finest
//! where its topology is complex.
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
//! 6. `not_flat`: the exact surface points near K — the fine vertices and
//!    grid-edge crossings of the cells within half K's size around it, a
//!    window of twice K's size — are not a height field over their
//!    least-squares plane (a fine face normal against the window's mean
//!    normal) or lie farther than tolerance / 2 from it (voxels).
//!    Coarse faces join vertices that are all on S inside such windows, so
//!    surface and faces stay in a slab of width tolerance about the plane;
//!    the tests measure the real two-sided distance independently.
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

#include "engine/uniform/dual_contour.h"
#include "engine/volume/volume.h"
#include "octree/octree.h"
#include "octree/parallel.h"

namespace isoray {

//! One fine cell that holds surface, in octree index space.
struct FineCell {
    std::uint64_t code = 0;  //!< Morton code of (x, y, z) at the finest level
    std::uint32_t x = 0, y = 0, z = 0;
    std::uint32_t first_vertex = 0;  //!< its vertices are consecutive
    std::uint32_t vertex_count = 0;
    bool is_simple = false;  //!< see rule 1 of the file comment
};

//! \brief The uniform dual mesh indexed by octree cell: what build_octree
//! and adaptive_contour read. Octree index x = sample index i − lo.
struct FineSurface {
    octree::RootBox box;  //!< the cell grid (dims − 1, or dims + 1 padded)
    int lo = 0;           //!< −1 when close_boundary pads the volume
    std::vector<FineCell> cells;  //!< sorted by code
    //! Per fine vertex: index into `cells`, or kNoFineCell (box crossing).
    std::vector<std::uint32_t> vertex_cell;
    //! Faces around each vertex (CSR): face f < triangles.size() is a
    //! triangle, else quad f − triangles.size().
    std::vector<std::uint32_t> face_offset, faces;
    //! Exclusive prefix count of non-simple cells (size cells.size() + 1).
    std::vector<std::uint32_t> complex_prefix;
    //! Per face (triangles, then quads), twice its area vector in index
    //! space; its direction is the face normal (positive → negative side).
    std::vector<Eigen::Vector3d> face_area;
    //! Per cell (CSR, point_offset has cells.size() + 1 entries): the exact
    //! surface points the flatness rule reads, in octree index space
    //! (voxels): the crossings on the three grid edges from the cell's min
    //! corner, then its fine vertices. Stored in cell order, so the cells
    //! of a code range own one contiguous run of points.
    std::vector<std::uint32_t> point_offset;
    std::vector<Eigen::Vector3d> points;

    //! Bucket table over the top `prefix_level` levels of the Morton code:
    //! the cells whose code >> 3·(box.depth − prefix_level) is p are
    //! cells[prefix_start[p], prefix_start[p + 1]) (8^prefix_level + 1
    //! entries), so a lookup searches one bucket — none for a key at level ≤
    //! prefix_level — instead of all of `cells`. Empty: search all of them.
    int prefix_level = 0;
    std::vector<std::uint32_t> prefix_start;

    //! Rebuilds prefix_start for `cells` (sorted by code): prefix_level is
    //! the deepest level with at most 8 buckets per cell (≤ 32 bytes per
    //! cell), at most box.depth.
    void index_codes();
    //! The index range [begin, end) of `cells` inside `key`.
    std::pair<std::size_t, std::size_t> cells_in(const octree::CellKey& key)
        const;
    //! The index range of `cells` with code in [c0, c1), c0 ≤ c1 ≤ 8^depth.
    std::pair<std::size_t, std::size_t> cells_in_codes(std::uint64_t c0,
                                                       std::uint64_t c1) const {
        return {lower_bound(c0), lower_bound(c1)};
    }
    //! The first index of `cells` with code ≥ `code` (std::lower_bound over
    //! all of `cells`, answered within one bucket).
    std::size_t lower_bound(std::uint64_t code) const;
    //! The same within [first, last), when lower_bound(code) is known to
    //! lie there.
    std::size_t lower_bound_in(std::size_t first, std::size_t last,
                               std::uint64_t code) const;
};

inline constexpr std::uint32_t kNoFineCell = 0xffffffffu;

//! \brief Samples and positions in octree index space (voxels): grid point
//! (x, y, z) is sample (x + lo, y + lo, z + lo); outside the volume (the
//! close_boundary padding) the volume's minimum.
struct OctreeGridSampler {
    VolumeView view;
    int lo = 0;
    double outside = 0.0;

    OctreeGridSampler(const VolumeView& v, int lo_);
    double operator()(long x, long y, long z) const;
    Eigen::Vector3d to_index(const Eigen::Vector3d& world) const;
    Eigen::Vector3d to_world(const Eigen::Vector3d& index) const;
};

//! Indexes `fine` (from dual_contour with record_vertex_cells and
//! FaceKind::Quads) over `volume` at `isovalue`.
//! \throw InvalidInput if `fine` has no vertex cells recorded.
FineSurface index_fine_surface(const VolumeView& volume,
                               const DualContourResult& fine, double isovalue,
                               bool close_boundary);

struct BuildOctreeParams {
    double isovalue = 0.0;   //!< field units
    double tolerance = 0.0;  //!< voxels; ≤ 0 keeps the surface finest
    bool close_boundary = false;  //!< as the fine mesh was built
    //! Cells that must be split (with every cell containing them), e.g.
    //! leaves whose coarse faces folded; any order.
    std::vector<octree::CellKey> force_split{};
    ExecutionPolicy policy = ExecutionPolicy::Parallel;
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
