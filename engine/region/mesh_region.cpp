#include "engine/region/mesh_region.h"

#include <algorithm>
#include <stdexcept>

#include "engine/detail/tie_depth.h"
#include "engine/mesh/compact_vertices.h"
#include "engine/uniform/detail/fine_mesh.h"

namespace isoray {
namespace {

constexpr std::uint64_t kMaxCellVertices = 32;  // ranks in a cell key

// Cell and edge numbering over the grid's cells (see the file comment).
struct GridNumbering {
    Eigen::Vector3i lo;  // cell_grid's lo, all three equal
    Eigen::Vector3i n;   // cells per axis

    std::uint64_t cell(const Eigen::Vector3i& c) const {
        const Eigen::Vector3i x = c - lo;
        return (std::uint64_t(x.z()) * std::uint64_t(n.y()) + std::uint64_t(x.y())) *
                   std::uint64_t(n.x()) +
               std::uint64_t(x.x());
    }
    std::uint64_t edge(const Eigen::Vector3i& sample, int axis) const {
        const Eigen::Vector3i x = sample - lo;
        return ((std::uint64_t(x.z()) * std::uint64_t(n.y() + 1) + std::uint64_t(x.y())) *
                    std::uint64_t(n.x() + 1) +
                std::uint64_t(x.x())) *
                   3 +
               std::uint64_t(axis);
    }
};

}  // namespace

CellBox cell_grid(const VolumeGeometry& geometry, bool close_boundary) {
    const int lo = close_boundary ? -1 : 0;
    const int extra = close_boundary ? 0 : -1;
    return {Eigen::Vector3i::Constant(lo),
            geometry.dims + Eigen::Vector3i::Constant(extra)};
}

RegionMesh mesh_region(const SampleSource& source, const CellBox& cells,
                       const DualContourParams& params, std::optional<double> padding) {
    const VolumeGeometry& g = source.geometry();
    const CellBox grid = cell_grid(g, params.close_boundary);
    if (!std::isfinite(params.isovalue))
        throw InvalidInput("mesh_region: isovalue must be finite");
    if (g.dims.minCoeff() < 2)
        throw InvalidInput("mesh_region: every dimension needs at least 2 samples");
    if (!cells.empty() && ((cells.lo.array() < grid.lo.array()).any() ||
                           (cells.hi.array() > grid.hi.array()).any()))
        throw InvalidInput("mesh_region: the box of cells leaves the grid");
    RegionMesh out;
    if (cells.empty()) return out;

    // The box with one layer of halo cells, clipped to the grid; its
    // samples, the padding layer included with close_boundary.
    const Eigen::Vector3i clo = (cells.lo.array() - 1).max(grid.lo.array());
    const Eigen::Vector3i chi = (cells.hi.array() + 1).min(grid.hi.array());
    const SampleBox samples{clo, chi - clo + Eigen::Vector3i::Ones()};
    std::optional<double> outside;
    if (params.close_boundary)
        outside = padding ? *padding : source.value_range().min;
    const Volume copy = read_box(source, samples, outside);
    out.stats.samples_read = samples.count();

    // The copy meshed in the grid's frame: positions from grid indices,
    // the grid's tie depth; its padding is data, so no padding of its own.
    VolumeView grid_view;
    grid_view.geometry = g;
    const detail::GridFrame frame{
        samples.lo, detail::float32_tie_depth(grid_view, grid.lo.cast<double>(),
                                              grid.hi.cast<double>())};
    DualContourParams dp = params;
    dp.close_boundary = false;
    detail::FineMesh fine = detail::dual_contour_with_cells(copy.view(), dp, &frame);

    // Per vertex: the grid coordinates that decide a face's owner, and its key.
    const GridNumbering numbering{grid.lo, grid.hi - grid.lo};
    const Eigen::Vector3i n_local = samples.dims - Eigen::Vector3i::Ones();
    const std::size_t nv = fine.mesh.points_world.size();
    std::vector<Eigen::Vector3i> at(nv);
    std::vector<std::uint64_t> key(nv);
    std::int64_t last_cell = detail::kNoCell;
    std::uint64_t rank = 0;
    for (std::size_t v = 0; v < nv; ++v) {
        const std::int64_t e = fine.vertex_edge[v];
        if (e != detail::kNoEdge) {
            const int axis = int(e % 3);
            std::int64_t s = e / 3;
            const std::int64_t nx = n_local.x() + 1, ny = n_local.y() + 1;
            const Eigen::Vector3i local(int(s % nx), int((s / nx) % ny), int(s / (nx * ny)));
            at[v] = local + samples.lo;
            key[v] = 2 * numbering.edge(at[v], axis) + 1;
            continue;
        }
        const std::int64_t c = fine.vertex_cell[v];
        if (c == detail::kNoCell)
            throw std::logic_error("mesh_region: a vertex with neither cell nor edge");
        const Eigen::Vector3i local(int(c % n_local.x()),
                                    int((c / n_local.x()) % n_local.y()),
                                    int(c / (std::int64_t(n_local.x()) * n_local.y())));
        at[v] = local + samples.lo;
        rank = c == last_cell ? rank + 1 : 0;
        last_cell = c;
        if (rank >= kMaxCellVertices)
            throw std::logic_error("mesh_region: more vertices in one cell than keys allow");
        key[v] = 2 * (kMaxCellVertices * numbering.cell(at[v]) + rank);
    }

    // The faces this box owns. A crossing on the grid's high box faces
    // has its edge's first sample just past the last cell: clamped back.
    const Eigen::Vector3i last = grid.hi - Eigen::Vector3i::Ones();
    const auto owned = [&](const std::uint32_t* f, int k) {
        Eigen::Vector3i owner = at[f[0]];
        for (int i = 1; i < k; ++i) owner = owner.cwiseMax(at[f[i]]);
        return cells.contains(owner.cwiseMin(last));
    };
    std::vector<std::array<std::uint32_t, 3>> tris;
    std::vector<std::array<std::uint32_t, 4>> quads;
    for (const auto& f : fine.mesh.triangles)
        if (owned(f.data(), 3)) tris.push_back(f);
    for (const auto& f : fine.mesh.quads)
        if (owned(f.data(), 4)) quads.push_back(f);
    const std::vector<std::uint32_t> kept = compact_vertices(nv, tris, quads);
    out.mesh.points_world.reserve(kept.size());
    out.vertex_key.reserve(kept.size());
    for (const std::uint32_t v : kept) {
        out.mesh.points_world.push_back(fine.mesh.points_world[v]);
        out.vertex_key.push_back(key[v]);
    }
    out.mesh.triangles = std::move(tris);
    out.mesh.quads = std::move(quads);
    out.stats.vertices = out.mesh.points_world.size();
    out.stats.triangles = out.mesh.triangles.size();
    out.stats.quads = out.mesh.quads.size();
    return out;
}

RegionMesh stitch_regions(std::span<const RegionMesh> regions) {
    // (key, region, vertex) sorted by key: one output vertex per key.
    struct Entry {
        std::uint64_t key;
        std::uint32_t region, vertex;
    };
    std::vector<Entry> all;
    for (std::size_t r = 0; r < regions.size(); ++r)
        for (std::size_t v = 0; v < regions[r].vertex_key.size(); ++v)
            all.push_back({regions[r].vertex_key[v], std::uint32_t(r), std::uint32_t(v)});
    std::sort(all.begin(), all.end(), [](const Entry& a, const Entry& b) {
        return a.key != b.key ? a.key < b.key
               : a.region != b.region ? a.region < b.region
                                      : a.vertex < b.vertex;
    });
    RegionMesh out;
    std::vector<std::vector<std::uint32_t>> index(regions.size());
    for (std::size_t r = 0; r < regions.size(); ++r)
        index[r].resize(regions[r].vertex_key.size());
    for (const Entry& e : all) {
        const Eigen::Vector3d& p = regions[e.region].mesh.points_world[e.vertex];
        if (out.vertex_key.empty() || out.vertex_key.back() != e.key) {
            out.vertex_key.push_back(e.key);
            out.mesh.points_world.push_back(p);
        } else if (out.mesh.points_world.back() != p) {
            throw std::logic_error("stitch_regions: one vertex key with two positions");
        }
        index[e.region][e.vertex] = std::uint32_t(out.vertex_key.size() - 1);
    }
    for (std::size_t r = 0; r < regions.size(); ++r) {
        for (auto f : regions[r].mesh.triangles) {
            for (auto& v : f) v = index[r][v];
            out.mesh.triangles.push_back(f);
        }
        for (auto f : regions[r].mesh.quads) {
            for (auto& v : f) v = index[r][v];
            out.mesh.quads.push_back(f);
        }
        out.stats.samples_read += regions[r].stats.samples_read;
    }
    out.stats.vertices = out.mesh.points_world.size();
    out.stats.triangles = out.mesh.triangles.size();
    out.stats.quads = out.mesh.quads.size();
    return out;
}

}  // namespace isoray
