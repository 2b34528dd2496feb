#include "sculpt_world.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>

#include "engine/exceptions.h"
#include "octree/parallel.h"
#include "chunk_glb.h"
#include "progress.h"

namespace sculpt {
namespace {

// The distance from p to the segment [a, b].
double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                        const Eigen::Vector3d& b) {
    const Eigen::Vector3d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return (p - (a + t * ab)).norm();
}

struct Scene {
    double X, Y, Z, s;  // the grid's extent and its smaller horizontal side
    // Ground height (voxels) at (x, y): a base, two hills and gentle waves.
    double height(double x, double y) const {
        const auto hill = [&](double cx, double cy, double r, double h) {
            const double dx = x - cx * X, dy = y - cy * Y;
            return h * std::exp(-(dx * dx + dy * dy) / (r * r * s * s));
        };
        return 0.3 * Z + hill(0.3, 0.6, 0.2, 0.35 * Z) + hill(0.72, 0.3, 0.12, 0.2 * Z) +
               0.02 * Z * std::sin(x / (0.05 * s)) * std::cos(y / (0.07 * s));
    }
    double ground(const Eigen::Vector3d& p) const {
        // h − z over |∇(h − z)|: close to the distance near the surface.
        const double e = 0.5;
        const double hx = (height(p.x() + e, p.y()) - height(p.x() - e, p.y())) / (2 * e);
        const double hy = (height(p.x(), p.y() + e) - height(p.x(), p.y() - e)) / (2 * e);
        return (height(p.x(), p.y()) - p.z()) / std::sqrt(1 + hx * hx + hy * hy);
    }
};

}  // namespace

double scene(const Eigen::Vector3d& p, const Eigen::Vector3i& dims) {
    const Scene sc{double(dims.x() - 1), double(dims.y() - 1), double(dims.z() - 1),
                   double(std::min(dims.x(), dims.y()) - 1)};
    double f = sc.ground(p);
    // A tunnel through the big hill, rising to the east.
    const double base = 0.3 * sc.Z;
    const Eigen::Vector3d a(0.12 * sc.X, 0.6 * sc.Y, base + 0.06 * sc.Z);
    const Eigen::Vector3d b(0.5 * sc.X, 0.62 * sc.Y, base + 0.12 * sc.Z);
    f = std::min(f, segment_distance(p, a, b) - std::max(1.5, 0.025 * sc.s));
    // A sphere floating over the east.
    const Eigen::Vector3d c(0.72 * sc.X, 0.72 * sc.Y, 0.75 * sc.Z);
    f = std::max(f, std::max(2.0, 0.04 * sc.s) - (p - c).norm());
    // A box sunk a little into the ground.
    const Eigen::Vector3d bc(0.78 * sc.X, 0.12 * sc.Y, sc.height(0.78 * sc.X, 0.12 * sc.Y));
    const Eigen::Vector3d half = Eigen::Vector3d(0.03, 0.02, 0.025) * sc.s +
                                 Eigen::Vector3d::Constant(1.5);
    const Eigen::Vector3d q = (p - bc).cwiseAbs() - half;
    f = std::max(f, -(q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0)));
    // A torus lying on the ground.
    const Eigen::Vector3d tc(0.42 * sc.X, 0.2 * sc.Y, sc.height(0.42 * sc.X, 0.2 * sc.Y) + 1);
    const double R = std::max(3.0, 0.05 * sc.s), r = std::max(1.2, 0.015 * sc.s);
    const double ring = std::hypot(p.x() - tc.x(), p.y() - tc.y()) - R;
    f = std::max(f, r - std::hypot(ring, p.z() - tc.z()));
    return f;
}

float SculptWorld::stored(double v) const {
    v = std::clamp(v, -params_.truncation, params_.truncation);
    if (params_.quantum > 0) v = params_.quantum * std::round(v / params_.quantum);
    return float(v);
}

SculptWorld::SculptWorld(const WorldParams& params) : params_(params) {
    const int brick = params.brick;
    if (brick < 8 || brick > 256 || (brick & (brick - 1)) != 0)
        throw isoray::UsageError("the chunk size must be a power of two from 8 to 256 cells");
    if ((params.chunks.array() < 1).any() || (params.chunks.array() > 1024).any())
        throw isoray::UsageError("chunks per axis must be 1 to 1024");
    if (!(params.truncation >= 2 && params.truncation <= 64))
        throw isoray::UsageError("the truncation must be 2 to 64 voxels");
    if (!(params.quantum >= 0 && params.quantum <= params.truncation / 2))
        throw isoray::UsageError("the quantum must be 0 to half the truncation");
    if (!(params.near >= 0 && params.near <= 1e6))
        throw isoray::UsageError("the near radius must be 0 to 1e6 voxels");
    if (!(params.tolerance >= 0 && std::isfinite(params.tolerance)))
        throw isoray::UsageError("the tolerance must be a finite number of voxels >= 0");
    // close_boundary adds a layer of cells around the samples: chunks·brick
    // cells a side are chunks·brick − 1 samples.
    const Eigen::Vector3i dims = params.chunks * brick - Eigen::Vector3i::Ones();
    if (double(dims.x()) * dims.y() * dims.z() > double(1 << 28))
        throw isoray::UsageError("a world of more than 2^28 samples");
    isoray::VolumeGeometry g;
    g.dims = dims;
    volume_ = isoray::Volume(g, isoray::DType::Float32);
    const std::span<float> v = volume_.samples<float>();
    const isoray::VolumeView view = volume_.view();
    // Slices in parallel: each sample is written once, by one thread.
    isoray::parallel_for(params.parallel ? isoray::ExecutionPolicy::Parallel
                                         : isoray::ExecutionPolicy::Sequential,
                         std::size_t(dims.z()), 1, [&](std::size_t k0, std::size_t k1) {
                             for (int k = int(k0); k < int(k1); ++k)
                                 for (int j = 0; j < dims.y(); ++j)
                                     for (int i = 0; i < dims.x(); ++i)
                                         v[view.index(i, j, k)] =
                                             stored(scene(Eigen::Vector3d(i, j, k), dims));
                         });
    source_ = std::make_unique<isoray::VolumeSource>(volume_.view());

    isoray::ChunkedMesherParams& p = mesher_params_;
    p.brick = brick;
    p.mesh.isovalue = 0;
    p.mesh.close_boundary = true;
    p.mesh.policy = params.parallel ? isoray::ExecutionPolicy::Parallel
                                    : isoray::ExecutionPolicy::Sequential;
    if (params.adaptive) {
        isoray::AdaptiveRegionParams a;
        a.brick = brick;
        a.adaptive.isovalue = 0;
        a.adaptive.tolerance = params.tolerance;
        a.adaptive.close_boundary = true;
        a.adaptive.policy = p.mesh.policy;
        a.brick_tolerance = [this](const isoray::CellBox& b) { return tolerance(b); };
        p.adaptive = a;
    }
    p.fine_cache_bytes = params.kept_bytes;
    const auto t0 = std::chrono::steady_clock::now();
    mesher_ = std::make_unique<isoray::ChunkedMesher>(*source_, p);
    initial_ms_ = examples::ms_since(t0);
}

double SculptWorld::tolerance(const isoray::CellBox& chunk) const {
    if (!player_) return params_.tolerance;
    // Cells are voxels; cell c spans samples c..c+1.
    const Eigen::Vector3d lo = chunk.lo.cast<double>();
    const Eigen::Vector3d hi = chunk.hi.cast<double>();
    const double d = (player_->cwiseMax(lo).cwiseMin(hi) - *player_).norm();
    return d < params_.near ? 0.0 : params_.tolerance;
}

MoveReport SculptWorld::move_player(const Eigen::Vector3d& p) {
    if (!p.allFinite()) throw isoray::UsageError("the player's position must be finite");
    MoveReport r;
    const auto t0 = std::chrono::steady_clock::now();
    player_ = p;
    if (params_.adaptive) {
        const isoray::ChunkUpdate u =
            mesher_->set_level_of_detail([this](const isoray::CellBox& b) { return tolerance(b); });
        r.decided = mesher_->stats().decided;
        r.remeshed = u.remeshed.size();
    }
    r.ms = examples::ms_since(t0);
    r.triangles = triangles();
    return r;
}

bool SculptWorld::reaches_world(const Brush& b) const {
    const isoray::SampleBox r = reach(b, params_.truncation);
    const Eigen::Vector3i& dims = geometry().dims;
    for (int a = 0; a < 3; ++a)
        if (r.dims[a] <= 0 || r.lo[a] >= dims[a] || r.lo[a] + r.dims[a] <= 0) return false;
    return true;
}

EditReport SculptWorld::edit(const Brush& b) {
    check(b, params_.truncation);
    if (!reaches_world(b))
        throw isoray::UsageError("the brush lies outside the world's box");
    EditReport rep;
    const auto t0 = std::chrono::steady_clock::now();
    const isoray::SampleBox r = reach(b, params_.truncation);
    const Eigen::Vector3i& dims = geometry().dims;
    const Eigen::Vector3i lo = r.lo.cwiseMax(0);
    const Eigen::Vector3i hi = (r.lo + r.dims).cwiseMin(dims);  // exclusive
    {
        const Eigen::Vector3d extent =
            b.shape == Shape::Sphere ? Eigen::Vector3d::Constant(b.radius) : b.half;
        const Eigen::Vector3d top = (dims - Eigen::Vector3i::Ones()).cast<double>();
        rep.clipped = ((b.centre - extent).array() < 0).any() ||
                      ((b.centre + extent).array() > top.array()).any();
    }
    const std::span<float> v = volume_.samples<float>();
    const isoray::VolumeView view = volume_.view();

    // smooth reads the old values one sample around what it writes.
    std::vector<float> old;
    Eigen::Vector3i olo = lo, ohi = hi;
    if (b.mode == Mode::Smooth) {
        olo = (lo - Eigen::Vector3i::Ones()).cwiseMax(0);
        ohi = (hi + Eigen::Vector3i::Ones()).cwiseMin(dims);
        const Eigen::Vector3i od = ohi - olo;
        old.resize(std::size_t(od.x()) * od.y() * od.z());
        for (int k = olo.z(); k < ohi.z(); ++k)
            for (int j = olo.y(); j < ohi.y(); ++j)
                std::memcpy(&old[(std::size_t(k - olo.z()) * od.y() + (j - olo.y())) * od.x()],
                            &v[view.index(olo.x(), j, k)], sizeof(float) * std::size_t(od.x()));
    }
    const auto old_at = [&](int i, int j, int k) {
        const Eigen::Vector3i od = ohi - olo;
        return old[(std::size_t(k - olo.z()) * od.y() + (j - olo.y())) * od.x() + (i - olo.x())];
    };

    Eigen::Vector3i clo = hi, chi = lo;  // bounds of the changed samples
    for (int k = lo.z(); k < hi.z(); ++k)
        for (int j = lo.y(); j < hi.y(); ++j)
            for (int i = lo.x(); i < hi.x(); ++i) {
                const Eigen::Vector3d p(i, j, k);
                float& sample = v[view.index(i, j, k)];
                const double f = sample;
                double out = f;
                switch (b.mode) {
                    case Mode::Add:
                        out = -smooth_min(-f, -shape_distance(b, p), b.blend);
                        break;
                    case Mode::Subtract:
                        out = smooth_min(f, -shape_distance(b, p), b.blend);
                        break;
                    case Mode::Set: out = shape_distance(b, p); break;
                    case Mode::Smooth: {
                        const Eigen::Vector3d d = p - b.centre;
                        const double t = b.shape == Shape::Sphere
                                             ? d.norm() / b.radius
                                             : d.cwiseAbs().cwiseQuotient(b.half).maxCoeff();
                        if (t >= 1) break;
                        double sum = 0;
                        int n = 0;
                        for (int z = std::max(k - 1, 0); z <= std::min(k + 1, dims.z() - 1); ++z)
                            for (int y = std::max(j - 1, 0); y <= std::min(j + 1, dims.y() - 1); ++y)
                                for (int x = std::max(i - 1, 0); x <= std::min(i + 1, dims.x() - 1); ++x) {
                                    sum += old_at(x, y, z);
                                    ++n;
                                }
                        const double w = b.strength * (1 - t * t) * (1 - t * t);
                        out = f + w * (sum / n - f);
                        break;
                    }
                }
                const float s = stored(out);
                if (std::bit_cast<std::uint32_t>(s) == std::bit_cast<std::uint32_t>(sample))
                    continue;
                sample = s;
                ++rep.samples;
                const Eigen::Vector3i at(i, j, k);
                clo = clo.cwiseMin(at);
                chi = chi.cwiseMax(at + Eigen::Vector3i::Ones());
            }
    rep.field_ms = examples::ms_since(t0);
    if (rep.samples > 0) {
        rep.changed = {clo, chi - clo};
        source_->samples_changed();
        const auto t1 = std::chrono::steady_clock::now();
        const isoray::ChunkUpdate u = mesher_->update(rep.changed);
        rep.mesh_ms = examples::ms_since(t1);
        rep.remeshed = u.remeshed.size();
        rep.remeshed_chunks = u.remeshed;
        rep.changed_chunks = u.changed.size();
    }
    rep.ms = examples::ms_since(t0);
    rep.triangles = triangles();
    return rep;
}

std::size_t SculptWorld::triangles() const {
    std::size_t n = 0;
    for (std::size_t b = 0; b < mesher_->brick_count(); ++b) {
        const auto& m = mesher_->brick_mesh(b).mesh;
        n += m.triangles.size() + 2 * m.quads.size();
    }
    return n;
}

Eigen::Vector3i SculptWorld::chunk_at(std::size_t b) const {
    // close_boundary's grid of cells starts at −1.
    return (mesher_->brick_box(b).lo + Eigen::Vector3i::Ones()) / params_.brick;
}

double SculptWorld::value(const Eigen::Vector3d& p) const {
    const isoray::VolumeView view = volume_.view();
    const std::span<const float> v = view.samples<float>();
    const Eigen::Vector3i& dims = geometry().dims;
    Eigen::Vector3i c;
    Eigen::Vector3d t;
    for (int a = 0; a < 3; ++a) {
        const double x = std::clamp(p[a], 0.0, double(dims[a] - 1));
        c[a] = std::min(int(std::floor(x)), std::max(dims[a] - 2, 0));
        t[a] = x - c[a];
    }
    const auto at = [&](int dx, int dy, int dz) {
        return double(v[view.index(std::min(c.x() + dx, dims.x() - 1),
                                   std::min(c.y() + dy, dims.y() - 1),
                                   std::min(c.z() + dz, dims.z() - 1))]);
    };
    double out = 0;
    for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx)
                out += at(dx, dy, dz) * (dx ? t.x() : 1 - t.x()) * (dy ? t.y() : 1 - t.y()) *
                       (dz ? t.z() : 1 - t.z());
    return out;
}

std::vector<Eigen::Vector3f> SculptWorld::normals(std::size_t b) const {
    const isoray::IndexedMesh& m = mesher_->brick_mesh(b).mesh;
    std::vector<Eigen::Vector3f> out;
    out.reserve(m.points_world.size());
    for (const Eigen::Vector3d& p : m.points_world) {
        Eigen::Vector3d g;
        for (int a = 0; a < 3; ++a) {
            const Eigen::Vector3d e = 0.5 * Eigen::Vector3d::Unit(a);
            g[a] = value(p + e) - value(p - e);
        }
        const double n = g.norm();
        out.push_back(n > 0 ? Eigen::Vector3f((-g / n).cast<float>()) : Eigen::Vector3f::UnitZ());
    }
    return out;
}

void SculptWorld::write_glb(const std::filesystem::path& path) const {
    examples::write_chunk_glb(
        *mesher_, [this](std::size_t b) { return chunk_at(b); },
        [this](std::size_t b) { return normals(b); }, path);
}

}  // namespace sculpt
