#pragma once
//! \file
//! \brief A grid meshed as bricks of cells that keeps each brick's mesh and
//! remeshes only the bricks an edit can change: chunks for games and
//! terrain (docs/regions.md). Uniform exact dual contouring through
//! mesh_region, so the bricks' meshes stitch into exactly the whole grid's
//! mesh after any sequence of edits.
//!
//! With ChunkedMesherParams::adaptive the bricks are the adaptive mesher's
//! (mesh_adaptive_region.h): each brick keeps its coarse leaves (phase 1)
//! and its mesh (phase 2); an edit or a new level-of-detail field decides
//! the leaves again where they can change, and remeshes the bricks whose
//! copies hold a changed sample or a brick whose leaves changed.
//!
//! A brick whose samples, with its halo, all lie on one side of the
//! isovalue is not meshed: each brick keeps its samples' min and max, and
//! the test combines its 26 neighbours' (and the padding value).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "engine/region/decide_brick_leaves.h"
#include "engine/region/mesh_region.h"
#include "engine/volume/sample_source.h"

namespace isoray {

struct ChunkedMesherParams {
    //! The mesh; `policy` decides whether bricks are meshed in parallel
    //! (each brick's mesher runs sequentially).
    DualContourParams mesh{};
    int brick = 32;  //!< cells per brick edge (the grid's last bricks are cut)
    //! The adaptive mesher instead, with its brick size (which replaces
    //! `brick`) and level-of-detail field; `mesh` is then unused.
    std::optional<AdaptiveRegionParams> adaptive{};
    //! Adaptive: bytes of what the bricks' samples give kept between
    //! changes — their fine meshes, and their leaves at each tolerance
    //! asked — least recently used dropped first (0: none kept). A level of
    //! detail changes only tolerances, so a brick it decides again at a
    //! tolerance it had takes its leaves back, and a brick it decides or
    //! meshes otherwise skips the fine meshing, most of the work; an edit
    //! drops what the bricks it reaches kept. The meshes are the same.
    std::size_t fine_cache_bytes = std::size_t(256) << 20;
};

struct ChunkUpdate {
    std::vector<std::size_t> remeshed;  //!< bricks meshed again, ascending
    std::vector<std::size_t> changed;   //!< of those, whose mesh differs
};

struct ChunkedMesherStats {
    std::size_t bricks = 0;
    std::size_t skipped = 0;  //!< found empty by the min/max test (last pass)
    std::size_t meshed = 0;   //!< meshed by mesh_region (last pass)
    //! Adaptive: bricks whose leaves were decided (last pass), and of them
    //! those whose leaves changed.
    std::size_t decided = 0;
    std::size_t leaves_changed = 0;
    //! Adaptive: bytes of fine meshes kept (now), and the brick jobs of
    //! the last pass that found theirs kept.
    std::size_t fine_bytes = 0;
    std::size_t fine_reused = 0;
};

class ChunkedMesher;

//! An adaptive change computed a few bricks at a time, to fit a frame
//! budget (ChunkedMesher::stage_level_of_detail, advance, commit). Its jobs
//! are first the bricks whose leaves are decided again, then the bricks
//! those leaves reach, meshed again. Until it is committed the mesher
//! shows its old meshes, whole and crack-free; once committed, its meshes
//! are bit for bit those set_level_of_detail gives.
class StagedUpdate {
public:
    bool ready() const { return planned_ && meshed_ == mesh_.size(); }
    std::size_t jobs_done() const { return decided_ + meshed_; }
    //! The next job decides a brick's leaves (else it meshes a brick).
    bool deciding() const { return decided_ < decide_.size(); }
    //! The decides left, plus the meshes once they are known (after the
    //! last decide; until then, the bricks already known to be meshed).
    std::size_t jobs_left() const {
        return decide_.size() - decided_ + mesh_.size() - meshed_;
    }

private:
    friend class ChunkedMesher;
    const ChunkedMesher* owner_ = nullptr;
    std::uint64_t generation_ = 0;  // the owner's when staged
    std::function<double(const CellBox&)> field_;
    std::vector<std::size_t> decide_;
    std::vector<BrickLeaves> fresh_;           // per decide_ entry
    std::vector<std::ptrdiff_t> fresh_of_;     // per brick: index into fresh_, or −1
    std::size_t decided_ = 0;
    bool planned_ = false;                     // mesh_ is final
    std::vector<std::size_t> mesh_;            // ascending once planned
    std::vector<RegionMesh> meshes_;           // per mesh_ entry
    std::vector<char> skipped_;                // per mesh_ entry: by the min/max test
    std::size_t meshed_ = 0;
    std::size_t leaves_changed_ = 0;
    std::size_t fine_reused_ = 0;
    // An edit's: the cells whose owned faces its samples can change (the
    // uniform mesher's reach), for bricks meshed without coarse leaves.
    std::optional<CellBox> edit_reach_;
};

class ChunkedMesher {
public:
    //! Meshes every brick of `source` (which must outlive this object).
    //! \throw InvalidInput for brick < 1, a non-finite isovalue, or as
    //! mesh_region.
    ChunkedMesher(const SampleSource& source, const ChunkedMesherParams& params);
    ~ChunkedMesher();
    ChunkedMesher(const ChunkedMesher&) = delete;
    ChunkedMesher& operator=(const ChunkedMesher&) = delete;

    std::size_t brick_count() const { return boxes_.size(); }
    const CellBox& brick_box(std::size_t b) const { return boxes_[b]; }
    const RegionMesh& brick_mesh(std::size_t b) const { return meshes_[b]; }
    const ChunkedMesherStats& stats() const { return stats_; }

    //! The samples of `changed` (clipped to the grid) have changed in the
    //! source: remeshes every brick whose mesh they can change — those with
    //! an owned face within two cells of them, and with close_boundary,
    //! when the grid's minimum (the padding) changed, those within two
    //! cells of the grid's box. Adaptive: decides again the leaves of the
    //! bricks whose copies (brick and halo) hold a cell of a changed sample
    //! (or the padding, when it changed), and remeshes those and the bricks
    //! whose copies hold a leaf that changed.
    ChunkUpdate update(const SampleBox& changed);

    //! Adaptive: replaces the level-of-detail field (AdaptiveRegionParams::
    //! brick_tolerance; empty: the fixed tolerance) and remeshes what the
    //! bricks whose tolerance changed reach.
    //! \throw InvalidInput if this mesher is not adaptive, or for a bad
    //! tolerance (then nothing is changed).
    ChunkUpdate set_level_of_detail(std::function<double(const CellBox&)> brick_tolerance);

    //! Adaptive: set_level_of_detail in steps. Evaluates the field on
    //! every brick and stages the change; nothing changes yet. The source
    //! must not change while an update is staged (an edit's update() makes
    //! it stale).
    //! \throw InvalidInput as set_level_of_detail (then nothing is staged).
    StagedUpdate stage_level_of_detail(std::function<double(const CellBox&)> brick_tolerance) const;
    //! Runs up to `jobs` (0: all) of `u`'s jobs, those of one kind in
    //! parallel as the mesher's policy says; returns how many ran.
    //! \throw std::logic_error if `u` is another mesher's, or was staged
    //! before this mesher last changed (update, commit, set_level_of_detail).
    std::size_t advance(StagedUpdate& u, std::size_t jobs) const;
    //! Runs `u`'s jobs until `deadline`, those of one kind in parallel:
    //! a job starts only while the time left exceeds the running mean plus
    //! two deviations of its kind's (decides, meshes: this mesher times
    //! every job that found its brick's fine meshes kept), and at least one
    //! runs. Returns how many ran. \throw as advance.
    std::size_t advance_until(StagedUpdate& u,
                              std::chrono::steady_clock::time_point deadline) const;
    //! Makes a ready update the mesher's meshes and leaves, and its field
    //! the level of detail. \throw std::logic_error as advance, or if `u`
    //! is not ready.
    ChunkUpdate commit(StagedUpdate&& u);

    //! Adaptive: brick b's coarse leaves (phase 1).
    const BrickLeaves& brick_leaves(std::size_t b) const { return leaves_[b]; }

    //! Every brick's mesh stitched (stitch_regions): the whole grid's mesh.
    RegionMesh stitched() const;

private:
    std::size_t index(const Eigen::Vector3i& brick) const;
    ValueRange read_range(std::size_t b) const;
    bool may_hold_surface(std::size_t b) const;
    void remesh(const std::vector<std::size_t>& bricks);
    // Adaptive: an update that decides the leaves of `decide` with `field`,
    // then meshes `mesh` and the bricks whose copies hold a leaf that
    // changed; of an edit, with the cells its samples reach (StagedUpdate::
    // edit_reach_).
    StagedUpdate stage(std::vector<std::size_t> decide, std::vector<std::size_t> mesh,
                       std::function<double(const CellBox&)> field,
                       std::optional<CellBox> edit_reach = std::nullopt) const;
    void check_staged(const StagedUpdate& u) const;
    void plan(StagedUpdate& u) const;  // after the last decide: the bricks to mesh
    CellBox copy_box(std::size_t b) const;  // the brick with its halo
    // The brick's tolerance under `field` (empty: the fixed tolerance).
    double tolerance(std::size_t b, const std::function<double(const CellBox&)>& field) const;
    // Calls f(n) for brick b and each of its (up to 26) neighbours n.
    template <class F>
    void for_each_neighbour(std::size_t b, const F& f) const {
        const Eigen::Vector3i at = (boxes_[b].lo - grid_.lo) / params_.brick;
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const Eigen::Vector3i n = at + Eigen::Vector3i(dx, dy, dz);
                    if ((n.array() >= 0).all() && (n.array() < count_.array()).all())
                        f(index(n));
                }
    }

    const SampleSource& source_;
    ChunkedMesherParams params_;
    CellBox grid_;
    Eigen::Vector3i count_;  // bricks per axis
    std::vector<CellBox> boxes_;
    std::vector<ValueRange> ranges_;  // of each brick's own samples
    double padding_ = 0;              // the grid's smallest sample
    std::vector<RegionMesh> meshes_;
    std::vector<BrickLeaves> leaves_;  // adaptive only
    ChunkedMesherStats stats_;
    std::uint64_t generation_ = 0;  // counts the changes, for staged updates
    // Adaptive: the bricks' kept fine meshes and the jobs' running costs.
    struct Kept;
    std::unique_ptr<Kept> kept_;
    std::size_t advance_impl(StagedUpdate& u, std::size_t jobs,
                             std::optional<std::chrono::steady_clock::time_point> deadline) const;
    // Drops kept fine meshes, least recently used first, to the budget.
    void trim_fine_cache() const;
};

}  // namespace isoray
