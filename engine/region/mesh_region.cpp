#include "engine/region/mesh_region.h"

#include <algorithm>
#include <stdexcept>
#include <type_traits>

#include "engine/mesh/compact_vertices.h"
#include "engine/region/detail/region_copy.h"
#include "engine/uniform/detail/fine_mesh.h"

namespace isoray {

using detail::key_vertices;
using detail::VertexKeys;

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
    detail::check_region("mesh_region", g, grid, cells, params.isovalue);
    RegionMesh out;
    if (cells.empty()) return out;

    // The box with one layer of halo cells, clipped to the grid, meshed in
    // the grid's frame; its padding is data, so no padding of its own.
    const CellBox halo{(cells.lo.array() - 1).max(grid.lo.array()),
                       (cells.hi.array() + 1).min(grid.hi.array())};
    const detail::CellsCopy copy =
        detail::read_cells(source, halo, params.close_boundary, padding);
    const SampleBox& samples = copy.samples;
    out.stats.samples_read = samples.count();
    const detail::GridFrame frame = detail::grid_frame(g, grid, samples.lo);
    DualContourParams dp = params;
    dp.close_boundary = false;
    detail::FineMesh fine =
        detail::dual_contour_with_cells(copy.volume.view(), dp, &frame);

    const VertexKeys keys = key_vertices(fine, samples, grid);
    const std::size_t nv = fine.mesh.points_world.size();

    // The faces this box owns.
    const auto owned = [&](const std::uint32_t* f, int k) {
        return cells.contains(keys.owner(f, k));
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
        out.vertex_key.push_back(keys.key[v]);
    }
    out.mesh.triangles = std::move(tris);
    out.mesh.quads = std::move(quads);
    out.stats.vertices = out.mesh.points_world.size();
    out.stats.triangles = out.mesh.triangles.size();
    out.stats.quads = out.mesh.quads.size();
    return out;
}

namespace {

// stitch_regions; with mutable regions, each region's buffers are released
// as soon as they are read, so the peak holds the output and what is left of
// the regions: keys once in the sort, points once copied, faces once
// renumbered. Every output buffer is reserved at its final size: growing one
// by doubling would hold its old and new copies at once.
template <class Region>
RegionMesh stitch(std::span<Region> regions) {
    constexpr bool release = !std::is_const_v<Region>;
    // (key, region, vertex) sorted by key: one output vertex per key.
    struct Entry {
        std::uint64_t key;
        std::uint32_t region, vertex;
    };
    std::size_t entries = 0, triangles = 0, quads = 0;
    for (const RegionMesh& r : regions) {
        entries += r.vertex_key.size();
        triangles += r.mesh.triangles.size();
        quads += r.mesh.quads.size();
    }
    std::vector<Entry> all;
    all.reserve(entries);
    std::vector<std::vector<std::uint32_t>> index(regions.size());
    for (std::size_t r = 0; r < regions.size(); ++r) {
        for (std::size_t v = 0; v < regions[r].vertex_key.size(); ++v)
            all.push_back({regions[r].vertex_key[v], std::uint32_t(r), std::uint32_t(v)});
        index[r].resize(regions[r].vertex_key.size());
        if constexpr (release) regions[r].vertex_key = std::vector<std::uint64_t>();
    }
    std::sort(all.begin(), all.end(), [](const Entry& a, const Entry& b) {
        return a.key != b.key ? a.key < b.key
               : a.region != b.region ? a.region < b.region
                                      : a.vertex < b.vertex;
    });
    std::size_t unique = 0;
    for (std::size_t i = 0; i < all.size(); ++i) unique += i == 0 || all[i].key != all[i - 1].key;
    RegionMesh out;
    out.vertex_key.reserve(unique);
    for (const Entry& e : all) {
        if (out.vertex_key.empty() || out.vertex_key.back() != e.key) out.vertex_key.push_back(e.key);
        index[e.region][e.vertex] = std::uint32_t(out.vertex_key.size() - 1);
    }
    all = std::vector<Entry>();

    // Points region by region: a key's first copy sets it, the others
    // must have its bits.
    out.mesh.points_world.resize(unique);
    std::vector<bool> placed(unique, false);
    for (std::size_t r = 0; r < regions.size(); ++r) {
        const auto& points = regions[r].mesh.points_world;
        for (std::size_t v = 0; v < points.size(); ++v) {
            const std::uint32_t i = index[r][v];
            if (!placed[i]) {
                out.mesh.points_world[i] = points[v];
                placed[i] = true;
            } else if (out.mesh.points_world[i] != points[v]) {
                throw std::logic_error("stitch_regions: one vertex key with two positions");
            }
        }
        if constexpr (release) regions[r].mesh.points_world = std::vector<Eigen::Vector3d>();
    }

    out.mesh.triangles.reserve(triangles);
    out.mesh.quads.reserve(quads);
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
        out.stats.broken_leaves += regions[r].stats.broken_leaves;
        index[r] = std::vector<std::uint32_t>();
        if constexpr (release) regions[r] = RegionMesh();
    }
    out.stats.vertices = out.mesh.points_world.size();
    out.stats.triangles = out.mesh.triangles.size();
    out.stats.quads = out.mesh.quads.size();
    return out;
}

}  // namespace

RegionMesh stitch_regions(std::span<const RegionMesh> regions) { return stitch(regions); }

RegionMesh stitch_regions(std::vector<RegionMesh>&& regions) {
    return stitch(std::span<RegionMesh>(regions));
}

}  // namespace isoray
