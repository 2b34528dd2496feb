#pragma once
//! \file
//! \brief A grid meshed as bricks of cells that keeps each brick's mesh and
//! remeshes only the bricks an edit can change: chunks for games and
//! terrain (docs/regions.md). Uniform exact dual contouring through
//! mesh_region, so the bricks' meshes stitch into exactly the whole grid's
//! mesh after any sequence of edits.
//!
//! A brick whose samples, with its one-cell halo, all lie on one side of
//! the isovalue is not meshed: each brick keeps its samples' min and max,
//! and the test combines its 26 neighbours' (and the padding value).

#include <cstddef>
#include <vector>

#include "engine/region/mesh_region.h"
#include "engine/volume/sample_source.h"

namespace isoray {

struct ChunkedMesherParams {
    //! The mesh; `policy` decides whether bricks are meshed in parallel
    //! (each brick's mesher runs sequentially).
    DualContourParams mesh;
    int brick = 32;  //!< cells per brick edge (the grid's last bricks are cut)
};

struct ChunkUpdate {
    std::vector<std::size_t> remeshed;  //!< bricks meshed again, ascending
    std::vector<std::size_t> changed;   //!< of those, whose mesh differs
};

struct ChunkedMesherStats {
    std::size_t bricks = 0;
    std::size_t skipped = 0;  //!< found empty by the min/max test (last pass)
    std::size_t meshed = 0;   //!< meshed by mesh_region (last pass)
};

class ChunkedMesher {
public:
    //! Meshes every brick of `source` (which must outlive this object).
    //! \throw InvalidInput for brick < 1, a non-finite isovalue, or as
    //! mesh_region.
    ChunkedMesher(const SampleSource& source, const ChunkedMesherParams& params);

    std::size_t brick_count() const { return boxes_.size(); }
    const CellBox& brick_box(std::size_t b) const { return boxes_[b]; }
    const RegionMesh& brick_mesh(std::size_t b) const { return meshes_[b]; }
    const ChunkedMesherStats& stats() const { return stats_; }

    //! The samples of `changed` (clipped to the grid) have changed in the
    //! source: remeshes every brick whose mesh they can change — those with
    //! an owned face within two cells of them, and with close_boundary,
    //! when the grid's minimum (the padding) changed, those within two
    //! cells of the grid's box.
    ChunkUpdate update(const SampleBox& changed);

    //! Every brick's mesh stitched (stitch_regions): the whole grid's mesh.
    RegionMesh stitched() const;

private:
    std::size_t index(const Eigen::Vector3i& brick) const;
    ValueRange read_range(std::size_t b) const;
    bool may_hold_surface(std::size_t b) const;
    void remesh(const std::vector<std::size_t>& bricks);

    const SampleSource& source_;
    ChunkedMesherParams params_;
    CellBox grid_;
    Eigen::Vector3i count_;  // bricks per axis
    std::vector<CellBox> boxes_;
    std::vector<ValueRange> ranges_;  // of each brick's own samples
    double padding_ = 0;              // the grid's smallest sample
    std::vector<RegionMesh> meshes_;
    ChunkedMesherStats stats_;
};

}  // namespace isoray
