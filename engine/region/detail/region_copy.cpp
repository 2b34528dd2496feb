#include "engine/region/detail/region_copy.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/detail/tie_depth.h"
#include "engine/exceptions.h"

namespace isoray::detail {
namespace {

constexpr std::uint64_t kMaxCellVertices = 32;  // ranks in a cell key

// Cell and edge numbering over the grid's cells (docs/regions.md).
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

void check_region(std::string_view who, const VolumeGeometry& g, const CellBox& grid,
                  const CellBox& cells, double isovalue) {
    const std::string w(who);
    if (!std::isfinite(isovalue)) throw InvalidInput(w + ": isovalue must be finite");
    if (g.dims.minCoeff() < 2)
        throw InvalidInput(w + ": every dimension needs at least 2 samples");
    if (!cells.empty() && ((cells.lo.array() < grid.lo.array()).any() ||
                           (cells.hi.array() > grid.hi.array()).any()))
        throw InvalidInput(w + ": the box of cells leaves the grid");
}

CellsCopy read_cells(const SampleSource& source, const CellBox& cells, bool close_boundary,
                     std::optional<double> padding) {
    const SampleBox samples{cells.lo, cells.hi - cells.lo + Eigen::Vector3i::Ones()};
    std::optional<double> outside;
    if (close_boundary) outside = padding ? *padding : source.value_range().min;
    return {samples, read_box(source, samples, outside)};
}

GridFrame grid_frame(const VolumeGeometry& g, const CellBox& grid,
                     const Eigen::Vector3i& samples_lo) {
    VolumeView grid_view;
    grid_view.geometry = g;
    return {samples_lo,
            float32_tie_depth(grid_view, grid.lo.cast<double>(), grid.hi.cast<double>())};
}

VertexKeys key_vertices(const FineMesh& fine, const SampleBox& samples, const CellBox& grid) {
    const GridNumbering numbering{grid.lo, grid.hi - grid.lo};
    const Eigen::Vector3i n_local = samples.dims - Eigen::Vector3i::Ones();
    const std::size_t nv = fine.mesh.points_world.size();
    VertexKeys out;
    out.at.resize(nv);
    out.key.resize(nv);
    out.last_cell = grid.hi - Eigen::Vector3i::Ones();
    auto& at = out.at;
    auto& key = out.key;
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
    return out;
}

}  // namespace isoray::detail

namespace isoray {

Eigen::Vector3i key_position(std::uint64_t key, const CellBox& grid) {
    const Eigen::Vector3i n = grid.hi - grid.lo;
    const auto unflat = [&](std::uint64_t i, std::uint64_t nx, std::uint64_t ny) {
        const Eigen::Vector3i local(int(i % nx), int(i / nx % ny), int(i / (nx * ny)));
        return Eigen::Vector3i(local + grid.lo);
    };
    if (key % 2 == 1)
        return unflat((key / 2) / 3, std::uint64_t(n.x()) + 1, std::uint64_t(n.y()) + 1);
    return unflat((key / 2) / detail::kMaxCellVertices, std::uint64_t(n.x()), std::uint64_t(n.y()));
}

}  // namespace isoray

