#pragma once
//! \file
//! \brief Configuration census of a volume: classify every cell (8 adjacent
//! samples) at an isovalue and count configurations, tunnel cells and
//! points per cell — the data behind `isoray cells --in … --iso V`.

#include <array>
#include <cstdint>

#include "engine/cell/configuration_table.h"
#include "engine/cell/place_points.h"
#include "engine/volume/volume.h"

namespace isoray {

struct CensusParams {
    double isovalue = 0.0;  //!< field units
    PlacementMode mode = PlacementMode::Diagonal;
};

struct CensusStats {
    std::uint64_t cells = 0;         //!< all cells visited
    std::uint64_t active_cells = 0;  //!< cells with at least one cut edge
    std::uint64_t points = 0;
    std::uint64_t projected_fallbacks = 0;
    std::uint64_t unexpected_patterns = 0;
};

struct CensusResult {
    //! Cells per configuration, indexed like kConfigurations (0 = inactive).
    std::array<std::uint64_t, kConfigurationCount> per_configuration{};
    std::uint64_t tunnel_cells = 0;  //!< a component joined through the body
    //! points_per_cell[n]: active cells that received n points.
    std::array<std::uint64_t, kMaxCellPoints + 1> points_per_cell{};
    CensusStats stats;
};

//! \throw InvalidInput if a dimension is < 2 (no cells).
CensusResult cell_census(const VolumeView& volume, const CensusParams& params = {});

}  // namespace isoray
