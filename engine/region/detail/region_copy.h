#pragma once
// Internal to region meshing: a copy of a box of the grid's cells with its
// samples (the close_boundary padding materialised), the grid's frame it is
// meshed in (detail::GridFrame), and the global vertex keys and face owners
// of docs/regions.md for a mesh of such a copy.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "engine/region/mesh_region.h"
#include "engine/uniform/detail/fine_mesh.h"
#include "engine/volume/sample_source.h"
#include "engine/volume/volume.h"

namespace isoray::detail {

// Checks what every region call checks (a finite isovalue, 2 samples per
// axis, `cells` inside `grid`); `who` names the call in the message.
// \throw InvalidInput
void check_region(std::string_view who, const VolumeGeometry& g, const CellBox& grid,
                  const CellBox& cells, double isovalue);

struct CellsCopy {
    SampleBox samples;  // the grid samples copied (may include padding)
    Volume volume;      // their values; the grid's geometry (dims aside)
};

// The samples of `cells` (inside `grid`, the grid's cells with
// `close_boundary`), the padding layer holding `padding`, or else the
// source's minimum.
CellsCopy read_cells(const SampleSource& source, const CellBox& cells, bool close_boundary,
                     std::optional<double> padding);

// The frame a copy of `grid`'s samples starting at `samples_lo` is meshed
// in: positions from the grid's indices, the grid's tie depth.
GridFrame grid_frame(const VolumeGeometry& g, const CellBox& grid,
                     const Eigen::Vector3i& samples_lo);

struct VertexKeys {
    // Per fine vertex: the grid coordinates that decide a face's owner (its
    // cell, or its edge's first sample), and its key.
    std::vector<Eigen::Vector3i> at;
    std::vector<std::uint64_t> key;
    Eigen::Vector3i last_cell;  // the grid's, where owners are clamped

    // The owner of the polygon f[0..n) (fine vertex ids).
    Eigen::Vector3i owner(const std::uint32_t* f, int n) const {
        Eigen::Vector3i o = at[f[0]];
        for (int i = 1; i < n; ++i) o = o.cwiseMax(at[f[i]]);
        return o.cwiseMin(last_cell);
    }
};

// The keys of `fine` (vertex_cell and vertex_edge recorded), the mesh of
// the samples `samples` of a grid whose cells are `grid`.
// \throw std::logic_error for a vertex with neither cell nor edge, or more
// vertices in one cell than keys allow.
VertexKeys key_vertices(const FineMesh& fine, const SampleBox& samples, const CellBox& grid);

}  // namespace isoray::detail
