#include "terrain_world.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "chunk_glb.h"
#include "progress.h"

namespace terrain {

int LodRings::level(double distance) const {
    const int k = int(std::floor(std::log2(1 + std::max(0.0, distance) / ring)));
    return std::clamp(k, 0, levels);
}

double LodRings::tolerance(double distance) const {
    return base * std::ldexp(1.0, level(distance));
}

TerrainWorld::TerrainWorld(const TerrainField& field, const WorldParams& params,
                           const Eigen::Vector3d& camera)
    : field_(field), params_(params), lod_(params.lod), camera_(camera) {
    if (lod_.ring <= 0) lod_.ring = double(params.brick) * field.voxel();
    field_source_ = std::make_unique<isoray::FieldSource>(
        field.geometry(), [&field](const Eigen::Vector3d& p) { return field(p); });
    source_ = std::make_unique<isoray::CachedSource>(
        *field_source_, isoray::CachedSourceParams{.block = 16, .max_bytes = params.cache_bytes});
    isoray::ChunkedMesherParams p;
    isoray::AdaptiveRegionParams a;
    a.brick = params.brick;
    a.adaptive.isovalue = 0;
    a.adaptive.tolerance = lod_.base;
    a.adaptive.policy = params.parallel ? isoray::ExecutionPolicy::Parallel
                                        : isoray::ExecutionPolicy::Sequential;
    a.brick_tolerance = [this](const isoray::CellBox& b) { return lod_.tolerance(distance(b)); };
    p.adaptive = a;
    p.fine_cache_bytes = params.kept_bytes;
    const auto t0 = std::chrono::steady_clock::now();
    mesher_ = std::make_unique<isoray::ChunkedMesher>(*source_, p);
    initial_ms_ = examples::ms_since(t0);
}

double TerrainWorld::distance(const isoray::CellBox& box, const Eigen::Vector3d& camera) const {
    const auto& g = field_.geometry();
    const Eigen::Vector3d lo = g.origin_world + box.lo.cast<double>() * field_.voxel();
    const Eigen::Vector3d hi = g.origin_world + box.hi.cast<double>() * field_.voxel();
    return (camera.cwiseMax(lo).cwiseMin(hi) - camera).norm();
}

FrameReport TerrainWorld::frame(const Eigen::Vector3d& camera, double budget_ms) {
    const auto t0 = std::chrono::steady_clock::now();
    ++frame_;
    camera_ = camera;
    FrameReport r;
    if (!pending_) {
        pending_ = mesher_->stage_level_of_detail(
            [this, at = camera](const isoray::CellBox& b) {
                return lod_.tolerance(distance(b, at));
            });
        staged_frame_ = frame_;
    }
    // Jobs start while the engine's estimate of one still fits the budget
    // (at least one a frame).
    if (!pending_->ready()) {
        if (budget_ms > 0) {
            const auto deadline = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                           std::chrono::duration<double, std::milli>(budget_ms));
            r.jobs = mesher_->advance_until(*pending_, deadline);
        } else {
            r.jobs = mesher_->advance(*pending_, 0);
        }
    }
    r.pending = pending_->jobs_left();
    if (pending_->ready()) {
        const isoray::ChunkUpdate u = mesher_->commit(std::move(*pending_));
        pending_.reset();
        r.decided = mesher_->stats().decided;
        r.leaves_changed = mesher_->stats().leaves_changed;
        r.remeshed = u.remeshed.size();
        r.changed = u.changed.size();
        r.latency_frames = frame_ - staged_frame_ + 1;
        r.reused = mesher_->stats().fine_reused;
        r.committed = r.decided > 0;
    }
    r.ms = examples::ms_since(t0);
    r.triangles = triangles();
    r.kept_bytes = mesher_->stats().fine_bytes;
    return r;
}

std::size_t TerrainWorld::triangles() const {
    std::size_t n = 0;
    for (std::size_t b = 0; b < mesher_->brick_count(); ++b) {
        const auto& m = mesher_->brick_mesh(b).mesh;
        n += m.triangles.size() + 2 * m.quads.size();
    }
    return n;
}

int TerrainWorld::level(std::size_t b) const {
    const double t = mesher_->brick_leaves(b).stats.tolerance;
    return int(std::lround(std::log2(t / lod_.base)));
}

std::vector<Eigen::Vector3f> TerrainWorld::normals(std::size_t b) const {
    const isoray::IndexedMesh& m = mesher_->brick_mesh(b).mesh;
    std::vector<Eigen::Vector3f> out;
    out.reserve(m.points_world.size());
    for (const auto& p : m.points_world) {
        const Eigen::Vector3d g = field_.gradient(p);
        const double n = g.norm();
        out.push_back(n > 0 ? Eigen::Vector3f((-g / n).cast<float>()) : Eigen::Vector3f::UnitZ());
    }
    return out;
}

TerrainWorld::ChunkNormals TerrainWorld::all_normals() const {
    ChunkNormals out(mesher_->brick_count());
    for (std::size_t b = 0; b < out.size(); ++b) out[b] = normals(b);
    return out;
}

void TerrainWorld::write_glb(const std::filesystem::path& path,
                             const ChunkNormals& normals) const {
    examples::write_chunk_glb(
        *mesher_,
        [this](std::size_t b) { return Eigen::Vector3i(mesher_->brick_box(b).lo / params_.brick); },
        [&normals](std::size_t b) { return normals.at(b); }, path);
}

}  // namespace terrain
