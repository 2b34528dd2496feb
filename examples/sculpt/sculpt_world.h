#pragma once
// A destructible world: a grid of float32 samples of a signed field
// (positive inside the solid, voxels, truncated to ±truncation), meshed in
// chunks by the engine's ChunkedMesher, closed at the world's box. An edit
// writes the samples its brush changes, then the mesher remeshes only the
// chunks those samples reach; the chunks meet crack-free and their union
// is bit for bit the mesh of the edited field meshed afresh.
//
// World units are voxels: sample (i, j, k) sits at (i, j, k), z up.

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "brush.h"
#include "engine/region/chunked_mesher.h"
#include "engine/volume/sample_source.h"
#include "engine/volume/volume.h"

namespace sculpt {

struct WorldParams {
    Eigen::Vector3i chunks = Eigen::Vector3i(8, 8, 4);  // per axis, x y z
    int brick = 32;         // cells per chunk side: a power of two ≥ 8
    // Adaptive chunks (the default) within this many voxels of the exact
    // surface; 0 with adaptive = false: the uniform exact mesh.
    bool adaptive = true;
    double tolerance = 0.5;
    double truncation = 4;  // voxels, |field| ≤ this
    // > 0: every sample (the scene's and each edit's) is rounded to a
    // multiple of this, so that many sit exactly on the isovalue (ties).
    double quantum = 0;
    // With a player (move_player): chunks nearer than this (voxels, box to
    // player) are exact — tolerance 0, the uniform mesh, meshed and edited
    // as fast as it — and the others adaptive at `tolerance`. Edits in a
    // game happen near the player; the radius covers an edit's reach, a
    // chunk and its 8-cell halo (docs/sculpt.md).
    double near = 64;
    bool parallel = true;   // chunks meshed on all threads
    // What the adaptive mesher keeps between changes
    // (ChunkedMesherParams::fine_cache_bytes).
    std::size_t kept_bytes = std::size_t(256) << 20;
};

struct EditReport {
    double ms = 0;        // edit to mesh: field_ms + mesh_ms
    double field_ms = 0;  // writing the samples
    double mesh_ms = 0;   // the mesher's update
    bool clipped = false; // the brush's shape reached past the world's box
    std::size_t samples = 0;    // whose value changed
    isoray::SampleBox changed;  // their bounds (empty when none)
    std::size_t remeshed = 0;   // chunks meshed again
    std::vector<std::size_t> remeshed_chunks;  // which, ascending
    std::size_t changed_chunks = 0;  // of those, whose mesh differs
    std::size_t triangles = 0;  // in the whole world after the edit
};

struct MoveReport {
    double ms = 0;               // the level-of-detail change, committed
    std::size_t decided = 0;     // chunks whose tolerance changed
    std::size_t remeshed = 0;    // chunks meshed again
    std::size_t triangles = 0;   // in the whole world after it
};

// The field of the generated scene at p (voxels, positive inside, not yet
// truncated) in a world of `dims` samples: rolling ground with hills, a
// cave tunnel through the largest hill, a floating sphere, a box and a
// torus resting on the ground.
double scene(const Eigen::Vector3d& p, const Eigen::Vector3i& dims);

class SculptWorld {
public:
    // Samples the scene and meshes every chunk. Throws isoray::UsageError
    // for a brick, chunk count, tolerance, truncation or quantum out of
    // range (a world of more than 2^28 samples included).
    explicit SculptWorld(const WorldParams& params);
    // The mesher reads this object's samples.
    SculptWorld(const SculptWorld&) = delete;
    SculptWorld& operator=(const SculptWorld&) = delete;

    // Applies the brush (isoray::UsageError from check() on a bad one;
    // refused, with nothing changed, when its reach misses the world) and
    // remeshes what it changed.
    EditReport edit(const Brush& brush);
    // Adaptive: the chunks near `p` become exact, the others adaptive
    // (WorldParams::near), and what that changes is remeshed; uniform
    // chunks change nothing. Throws isoray::UsageError if p is not finite.
    MoveReport move_player(const Eigen::Vector3d& p);
    // The chunk's tolerance (voxels) under the current player.
    double tolerance(const isoray::CellBox& chunk) const;
    // True if the brush's reach meets the world's samples.
    bool reaches_world(const Brush& brush) const;

    const WorldParams& params() const { return params_; }
    const isoray::VolumeGeometry& geometry() const { return volume_.geometry(); }
    const isoray::Volume& volume() const { return volume_; }
    const isoray::SampleSource& source() const { return *source_; }
    const isoray::ChunkedMesher& mesher() const { return *mesher_; }
    const isoray::ChunkedMesherParams& mesher_params() const { return mesher_params_; }
    double initial_ms() const { return initial_ms_; }
    std::size_t triangles() const;
    // Chunk b's position in chunks per axis.
    Eigen::Vector3i chunk_at(std::size_t b) const;

    // The trilinear field at p (voxels), clamped to the grid.
    double value(const Eigen::Vector3d& p) const;
    // Unit normals −∇f/|∇f| (out of the solid) at chunk b's vertices, by
    // central differences of the trilinear field half a voxel wide.
    std::vector<Eigen::Vector3f> normals(std::size_t b) const;
    // One node per chunk with surface (chunk_X_Y_Z), float32 positions as
    // the engine computed them (bit-identical along seams), with normals.
    void write_glb(const std::filesystem::path& path) const;

private:
    float stored(double v) const;  // truncated, quantized, as float32

    WorldParams params_;
    isoray::Volume volume_;
    std::unique_ptr<isoray::VolumeSource> source_;
    isoray::ChunkedMesherParams mesher_params_;
    std::unique_ptr<isoray::ChunkedMesher> mesher_;
    double initial_ms_ = 0;
    std::optional<Eigen::Vector3d> player_;
};

}  // namespace sculpt
