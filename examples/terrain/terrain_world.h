#pragma once
// The terrain meshed in chunks: the field sampled block by block through
// the engine's FieldSource and CachedSource, meshed by its adaptive ChunkedMesher with a
// tolerance that grows with the distance to a camera, in rings as clipmaps
// do. Moving the camera remeshes only the chunks whose ring changed (and
// the neighbours their leaves reach); the engine's bricks meet crack-free
// at any mix of tolerances.

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "engine/region/chunked_mesher.h"
#include "engine/volume/cached_source.h"
#include "engine/volume/sample_source.h"
#include "terrain_field.h"

namespace terrain {

// Tolerance (voxels) base·2^k in ring k: distances [r·(2^k − 1), r·(2^(k+1) − 1))
// from the camera, k up to `levels`.
struct LodRings {
    double base = 0.5;   // voxels, ring 0's tolerance
    double ring = 0;     // metres, ring 0's radius
    int levels = 4;      // rings beyond the first
    int level(double distance) const;
    double tolerance(double distance) const;
};

struct WorldParams {
    int brick = 32;        // cells per chunk side (a power of two, >= 8)
    // Samples kept between reads (the engine's CachedSource, in blocks of
    // 16³): a chunk's halo and a chunk remeshed read them again instead of
    // evaluating the noise again.
    std::size_t cache_bytes = std::size_t(256) << 20;
    // What the engine keeps of the chunks between changes of detail (their
    // fine meshes, leaves and meshes: ChunkedMesherParams::fine_cache_bytes;
    // what a chunk with surface needs is in docs/performance.md): a chunk
    // whose share was dropped costs several times as much to remesh.
    std::size_t kept_bytes = std::size_t(1) << 30;
    LodRings lod{};        // ring = 0: one chunk's width
    bool parallel = true;  // chunks meshed on all threads
};

// One frame of the camera's flight: the level of detail for where the
// camera is staged (when no change is in progress), its brick jobs run
// while the frame's budget lasts, and once all have run the change is
// committed: every chunk it remeshed shows its new mesh at once, so the
// chunks shown are always one crack-free state.
struct FrameReport {
    double ms = 0;              // wall time of the frame's meshing work
    std::size_t jobs = 0;       // brick jobs (decides and meshes) run in it
    std::size_t pending = 0;    // jobs left of the change in progress after it
    bool committed = false;     // a change became visible at its end
    // Of the committed change: chunks whose leaves were decided again
    // (ring changed), of those whose leaves came out different, chunks
    // meshed again, of those whose mesh changed, and the frames from its
    // staging to its commit (1: within one frame).
    std::size_t decided = 0;
    std::size_t leaves_changed = 0;
    std::size_t remeshed = 0;
    std::size_t changed = 0;
    std::size_t latency_frames = 0;
    std::size_t reused = 0;     // of its jobs, those that found their brick's work kept
    std::size_t triangles = 0;  // in all chunks shown after it
    std::size_t kept_bytes = 0; // the engine keeps between changes (fine meshes, leaves, meshes)
};

class TerrainWorld {
public:
    TerrainWorld(const TerrainField& field, const WorldParams& params,
                 const Eigen::Vector3d& camera);
    // The mesher's level-of-detail field points back at this object.
    TerrainWorld(const TerrainWorld&) = delete;
    TerrainWorld& operator=(const TerrainWorld&) = delete;
    // Moves the camera and meshes for about `budget_ms`: brick jobs start
    // while the engine's estimate of one still fits (at least one while a
    // change is in progress; ChunkedMesher::advance_until); 0: no limit,
    // the whole change within this frame.
    FrameReport frame(const Eigen::Vector3d& camera, double budget_ms);
    // The camera moved and every change it makes committed (frame(camera, 0)).
    FrameReport move_camera(const Eigen::Vector3d& camera) { return frame(camera, 0); }
    // True while a change is staged and not yet committed.
    bool changing() const { return pending_.has_value(); }

    const isoray::ChunkedMesher& mesher() const { return *mesher_; }
    const TerrainField& field() const { return field_; }
    const isoray::SampleSource& source() const { return *source_; }
    const LodRings& lod() const { return lod_; }
    double initial_ms() const { return initial_ms_; }
    std::size_t triangles() const;
    // The ring of the level of detail chunk b shows (its tolerance's).
    int level(std::size_t b) const;
    // Metres from the camera to a box of cells (0 inside it).
    double distance(const isoray::CellBox& box) const { return distance(box, camera_); }
    double distance(const isoray::CellBox& box, const Eigen::Vector3d& camera) const;
    // Unit normals −∇f/|∇f| of the field at chunk b's vertices (out of the
    // ground; +z where the gradient vanishes).
    std::vector<Eigen::Vector3f> normals(std::size_t b) const;
    // normals() of every chunk, indexed by chunk: computed once for the
    // .glb and the pictures (six field values a vertex).
    using ChunkNormals = std::vector<std::vector<Eigen::Vector3f>>;
    ChunkNormals all_normals() const;
    // One node per chunk with surface (chunk_X_Y_Z), float32 positions as
    // the engine computed them (bit-identical along seams) and `normals`
    // (all_normals() when not given).
    void write_glb(const std::filesystem::path& path, const ChunkNormals& normals) const;
    void write_glb(const std::filesystem::path& path) const { write_glb(path, all_normals()); }

private:
    const TerrainField& field_;
    WorldParams params_;
    LodRings lod_;
    Eigen::Vector3d camera_;
    std::unique_ptr<isoray::FieldSource> field_source_;
    std::unique_ptr<isoray::CachedSource> source_;
    std::unique_ptr<isoray::ChunkedMesher> mesher_;
    double initial_ms_ = 0;
    std::optional<isoray::StagedUpdate> pending_;
    std::size_t frame_ = 0;         // frames flown
    std::size_t staged_frame_ = 0;  // the frame pending_ was staged in
};

}  // namespace terrain
