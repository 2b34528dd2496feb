#pragma once
//! \file
//! \brief Stage 5 (adapt), step 2 of adaptive_contour.h, first part: the
//! uniform dual mesh indexed by octree cell — fine cells sorted by Morton code,
//! each vertex's cell, the faces around each vertex, the exact surface points
//! a coarse leaf's faces are measured against — and the sampler in octree index space. Internal to
//! the adaptive mesher; its stages and tests read it.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/uniform/detail/fine_mesh.h"
#include "engine/volume/padded_sampler.h"
#include "engine/volume/volume.h"
#include "octree/octree.h"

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
    //! surface points the distance test of find_leaves_to_split reads, in
    //! octree index space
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

    OctreeGridSampler(const VolumeView& v, int lo_);
    double operator()(long x, long y, long z) const;
    Eigen::Vector3d to_index(const Eigen::Vector3d& world) const;
    Eigen::Vector3d to_world(const Eigen::Vector3d& index) const;

private:
    detail::PaddedSampler padded_;  // in sample indices
};

//! Indexes `fine` (detail::dual_contour_with_cells with FaceKind::Quads)
//! over `volume` at `isovalue`.
//! \throw InvalidInput if `fine` has no vertex cells recorded.
FineSurface index_fine_surface(const VolumeView& volume,
                               const detail::FineMesh& fine, double isovalue,
                               bool close_boundary);

}  // namespace isoray
