#include "engine/region/stream_mesh.h"

#include <algorithm>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/exceptions.h"
#include "engine/region/detail/region_copy.h"
#include "engine/region/mesh_adaptive_region.h"
#include "octree/parallel.h"

namespace isoray {

void MeshCollector::add_vertices(std::span<const Eigen::Vector3d> points_world,
                                 std::span<const std::uint64_t> keys) {
    mesh.points_world.insert(mesh.points_world.end(), points_world.begin(),
                             points_world.end());
    vertex_key.insert(vertex_key.end(), keys.begin(), keys.end());
}

void MeshCollector::add_faces(
    std::span<const std::array<std::uint32_t, 3>> triangles,
    std::span<const std::array<std::uint32_t, 4>> quads) {
    mesh.triangles.insert(mesh.triangles.end(), triangles.begin(),
                          triangles.end());
    mesh.quads.insert(mesh.quads.end(), quads.begin(), quads.end());
}

namespace {

// The mesher's work per cell of a brick's copy, bytes: above the peak heap
// stream_mesh holds with one brick in flight on a random field (every cell
// active, the densest surface there is), whose figures and command are in
// docs/performance.md; smooth and real fields take a fraction of it.
constexpr std::size_t kUniformBytesPerCell = 900;
constexpr std::size_t kAdaptiveBytesPerCell = 1300;

std::size_t cubed(std::size_t n) { return n * n * n; }

// The bricks of the grid in z-major order (x fastest).
struct BrickOrder {
    CellBox grid;
    int size = 0;
    Eigen::Vector3i count;

    std::size_t total() const {
        return std::size_t(count.x()) * count.y() * count.z();
    }
    std::size_t flat(const Eigen::Vector3i& b) const {
        return (std::size_t(b.z()) * std::size_t(count.y()) +
                std::size_t(b.y())) *
                   std::size_t(count.x()) +
               std::size_t(b.x());
    }
    Eigen::Vector3i unflat(std::size_t i) const {
        const auto nx = std::size_t(count.x()), ny = std::size_t(count.y());
        return {int(i % nx), int(i / nx % ny), int(i / (nx * ny))};
    }
    CellBox cells(std::size_t i) const {
        return brick_cells(grid, size, unflat(i));
    }
    // The brick holding cell `c` (inside the grid).
    Eigen::Vector3i of_cell(const Eigen::Vector3i& c) const {
        return (c - grid.lo) / size;
    }
    // The last and the first brick, in this order, of those within one
    // brick of `i`.
    std::size_t last_neighbour(std::size_t i) const {
        return flat((unflat(i).array() + 1).min(count.array() - 1));
    }
    std::size_t first_neighbour(std::size_t i) const {
        return flat((unflat(i).array() - 1).max(0));
    }
};

// Global vertex numbers: a vertex keeps its number while a brick still to
// come may use it (file comment), then is forgotten.
class VertexFront {
public:
    VertexFront(const BrickOrder& order, int reach)
        : order_(order), reach_(reach) {}

    // Numbers the vertices of brick `t`'s region mesh, appending the new
    // ones' positions to `fresh`; `global` gets every vertex's number.
    void number(std::size_t t, const RegionMesh& part,
                std::vector<Eigen::Vector3d>& fresh,
                std::vector<std::uint64_t>& fresh_keys,
                std::vector<std::uint32_t>& global) {
        const std::size_t nv = part.vertex_key.size();
        global.resize(nv);
        for (std::size_t v = 0; v < nv; ++v) {
            const std::uint64_t key = part.vertex_key[v];
            if (const auto it = held_.find(key); it != held_.end()) {
                global[v] = it->second;
                continue;
            }
            const Eigen::Vector3i at = key_position(key, order_.grid);
            const Eigen::Vector3i far = (at.array() + reach_)
                                            .min(order_.grid.hi.array() - 1)
                                            .max(order_.grid.lo.array());
            const std::size_t last = order_.flat(order_.of_cell(far));
            if (last < t)
                throw std::logic_error(
                    "stream_mesh: a vertex used by a brick past the last one "
                    "its "
                    "position allows (a duplicate would be written)");
            if (next_ == std::numeric_limits<std::uint32_t>::max())
                throw InvalidInput(
                    "stream_mesh: the mesh has more vertices than 32-bit "
                    "indices can number");
            global[v] = next_++;
            fresh.push_back(part.mesh.points_world[v]);
            fresh_keys.push_back(key);
            if (last > t) {
                held_.emplace(key, global[v]);
                expiring_[last].push_back(key);
            }
        }
        peak_ = std::max(peak_, held_.size());
    }

    // Brick `t` is done: forgets the vertices no later brick can use.
    void done(std::size_t t) {
        const auto it = expiring_.find(t);
        if (it == expiring_.end()) return;
        for (const std::uint64_t key : it->second) held_.erase(key);
        expiring_.erase(it);
    }

    std::size_t vertices() const { return next_; }
    std::size_t peak() const { return peak_; }

private:
    const BrickOrder& order_;
    int reach_;
    std::unordered_map<std::uint64_t, std::uint32_t> held_;
    std::unordered_map<std::size_t, std::vector<std::uint64_t>> expiring_;
    std::uint32_t next_ = 0;
    std::size_t peak_ = 0;
};

struct Mesher {
    const SampleSource& source;
    const BrickOrder& order;
    std::optional<double> padding;
    const DualContourParams* uniform = nullptr;
    const AdaptiveRegionParams* adaptive = nullptr;
    std::vector<BrickLeaves> leaves{};  // adaptive: per brick, while needed

    RegionMesh mesh(std::size_t t) const {
        const CellBox brick = order.cells(t);
        if (uniform) return mesh_region(source, brick, *uniform, padding);
        std::vector<BrickLeaf> near;
        const Eigen::Vector3i b = order.unflat(t);
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const Eigen::Vector3i nb = b + Eigen::Vector3i(dx, dy, dz);
                    if ((nb.array() < 0).any() ||
                        (nb.array() >= order.count.array()).any())
                        continue;
                    const auto& l = leaves[order.flat(nb)].leaves;
                    near.insert(near.end(), l.begin(), l.end());
                }
        return detail::collapse_region(source,
                                       brick_copy_cells(order.grid, brick),
                                       brick, near, *adaptive, padding);
    }
};

}  // namespace

std::size_t stream_mesh_brick_bytes(int brick, DType dtype, bool adaptive) {
    // The copy a brick is meshed from: one halo cell (uniform) or
    // kBrickHalo (adaptive) around it, one more sample per axis.
    const std::size_t cells =
        std::size_t(brick) + 2 * std::size_t(adaptive ? kBrickHalo : 1);
    const std::size_t per_cell =
        adaptive ? kAdaptiveBytesPerCell : kUniformBytesPerCell;
    return cubed(cells + 1) * dtype_size(dtype) + cubed(cells) * per_cell;
}

StreamMeshStats stream_mesh(const SampleSource& source,
                            const StreamMeshParams& params, MeshSink& sink) {
    const VolumeGeometry& g = source.geometry();
    const auto* uniform = std::get_if<DualContourParams>(&params.mesh);
    const auto* adaptive = std::get_if<AdaptiveRegionParams>(&params.mesh);
    const double iso =
        uniform ? uniform->isovalue : adaptive->adaptive.isovalue;
    const bool close =
        uniform ? uniform->close_boundary : adaptive->adaptive.close_boundary;
    const ExecutionPolicy policy =
        uniform ? uniform->policy : adaptive->adaptive.policy;
    const CellBox grid = cell_grid(g, close);
    detail::check_region("stream_mesh", g, grid, grid, iso);
    if (adaptive) detail::check_brick_size(*adaptive);
    if (uniform && params.brick < 4)
        throw InvalidInput(
            "stream_mesh: bricks need at least 4 cells a side (got " +
            std::to_string(params.brick) + ")");
    const BrickOrder order{
        grid, adaptive ? adaptive->brick : params.brick,
        brick_count(grid, adaptive ? adaptive->brick : params.brick)};

    const std::size_t first = std::min(params.first_brick, order.total());
    const std::size_t end = std::clamp(params.end_brick, first, order.total());
    StreamMeshStats stats;
    stats.bricks = end - first;
    stats.brick_bytes = stream_mesh_brick_bytes(order.size, source.dtype(),
                                                adaptive != nullptr);
    const std::size_t threads =
        policy == ExecutionPolicy::Parallel
            ? std::size_t(std::max(1, available_threads()))
            : 1;
    std::size_t in_flight = 2 * threads;
    if (params.max_bytes != 0) {
        if (params.max_bytes < stats.brick_bytes)
            throw InvalidInput(
                "stream_mesh: a memory limit of " +
                std::to_string(params.max_bytes >> 20) +
                " MiB holds no brick of " + std::to_string(order.size) +
                "³ cells, which takes about " +
                std::to_string((stats.brick_bytes + (1 << 20) - 1) >> 20) +
                " MiB; raise the limit or use smaller bricks");
        in_flight = std::min(in_flight, params.max_bytes / stats.brick_bytes);
    }
    stats.bricks_in_flight = in_flight;

    // Every sample is checked (a file source's pass) and the padding known
    // before anything reaches the sink.
    const ValueRange range = source.value_range();
    DualContourParams up;
    AdaptiveRegionParams ap;
    Mesher mesher{source, order,
                  close ? std::optional<double>(range.min) : std::nullopt};
    if (uniform) {
        up = *uniform;
        up.policy = ExecutionPolicy::Sequential;  // parallel over bricks
        mesher.uniform = &up;
    } else {
        ap = *adaptive;
        ap.adaptive.policy = ExecutionPolicy::Sequential;
        ap.progress = {};
        mesher.adaptive = &ap;
        mesher.leaves.resize(order.total());
    }

    VertexFront front(order, uniform ? 1 : 2 * kBrickHalo);
    // Adaptive: bricks [first_neighbour(first), decided) have leaves.
    std::size_t decided = first < end ? order.first_neighbour(first) : 0;
    std::vector<std::size_t>
        live;  // adaptive: decided bricks whose leaves are kept
    std::vector<RegionMesh> parts;
    std::vector<Eigen::Vector3d> fresh;
    std::vector<std::uint64_t> fresh_keys;
    std::vector<std::uint32_t> global;
    std::vector<std::array<std::uint32_t, 3>> tris;
    std::vector<std::array<std::uint32_t, 4>> quads;
    for (std::size_t t0 = first; t0 < end; t0 += in_flight) {
        const std::size_t t1 = std::min(end, t0 + in_flight);
        if (adaptive) {
            // The leaves of every brick these bricks' copies reach, decided
            // once each, at most in_flight at a time.
            std::size_t need = 0;
            for (std::size_t t = t0; t < t1; ++t)
                need = std::max(need, order.last_neighbour(t) + 1);
            while (decided < need) {
                const std::size_t d1 = std::min(need, decided + in_flight);
                parallel_for(
                    policy, d1 - decided, 1, [&](std::size_t b, std::size_t e) {
                        for (std::size_t i = decided + b; i < decided + e; ++i)
                            mesher.leaves[i] = decide_brick_leaves(
                                source, order.cells(i), ap, mesher.padding);
                    });
                for (std::size_t i = decided; i < d1; ++i) live.push_back(i);
                decided = d1;
            }
        }
        parts.assign(t1 - t0, RegionMesh{});
        parallel_for(policy, t1 - t0, 1, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) parts[i] = mesher.mesh(t0 + i);
        });
        for (std::size_t t = t0; t < t1; ++t) {
            RegionMesh& part = parts[t - t0];
            stats.samples_read += part.stats.samples_read;
            if (part.mesh.face_count() > 0) ++stats.surface_bricks;
            fresh.clear();
            fresh_keys.clear();
            front.number(t, part, fresh, fresh_keys, global);
            sink.add_vertices(fresh, fresh_keys);
            tris.resize(part.mesh.triangles.size());
            quads.resize(part.mesh.quads.size());
            for (std::size_t f = 0; f < tris.size(); ++f)
                for (int k = 0; k < 3; ++k)
                    tris[f][k] = global[part.mesh.triangles[f][k]];
            for (std::size_t f = 0; f < quads.size(); ++f)
                for (int k = 0; k < 4; ++k)
                    quads[f][k] = global[part.mesh.quads[f][k]];
            sink.add_faces(tris, quads);
            stats.triangles += tris.size();
            stats.quads += quads.size();
            front.done(t);
            part = RegionMesh{};
            if (params.progress) params.progress(t + 1 - first, end - first);
        }
        if (adaptive) {
            // Leaves no brick from t1 on reaches.
            std::erase_if(live, [&](std::size_t u) {
                if (order.last_neighbour(u) >= t1) return false;
                mesher.leaves[u] = BrickLeaves{};
                return true;
            });
        }
    }
    stats.vertices = front.vertices();
    stats.peak_front_vertices = front.peak();
    return stats;
}

}  // namespace isoray
