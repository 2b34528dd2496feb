#include "engine/cell/cell_census.h"

namespace isoray {

CensusResult cell_census(const VolumeView& volume, const CensusParams& params) {
    const Eigen::Vector3i& d = volume.dims();
    if (d.x() < 2 || d.y() < 2 || d.z() < 2)
        throw InvalidInput("cell census: every dimension needs at least 2 samples");
    CensusResult out;
    dispatch_dtype(volume.dtype, [&](auto tag) {
        using T = decltype(tag);
        const std::span<const T> s = volume.samples<T>();
        CellCorners cell;
        cell.isovalue = params.isovalue;
        // Serial: the census is a diagnostic, dominated by classification.
        for (int k = 0; k + 1 < d.z(); ++k)
            for (int j = 0; j + 1 < d.y(); ++j)
                for (int i = 0; i + 1 < d.x(); ++i) {
                    for (int c = 0; c < 8; ++c) {
                        const auto& o = cube::kCornerOffset[c];
                        cell.value[c] = double(s[volume.index(i + o[0], j + o[1], k + o[2])]);
                    }
                    ++out.stats.cells;
                    const CellTopology topo = classify_cell(cell);
                    ++out.per_configuration[topo.configuration];
                    if (topo.cut_edges == 0) continue;
                    ++out.stats.active_cells;
                    out.tunnel_cells += topo.is_tunnel();
                    out.stats.unexpected_patterns += topo.is_unexpected_pattern;
                    const CellPoints pts = place_cell_points(
                        cell, topo,
                        {.mode = params.mode, .cell = volume.index(i, j, k)});
                    ++out.points_per_cell[pts.count];
                    out.stats.points += pts.count;
                    out.stats.projected_fallbacks += std::uint64_t(pts.stats.projected_fallbacks);
                }
    });
    return out;
}

}  // namespace isoray
