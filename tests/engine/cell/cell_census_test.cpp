// Configuration census of small volumes whose answer is derivable by hand.
#include "engine/cell/cell_census.h"

#include <gtest/gtest.h>

namespace isoray {
namespace {

Volume cube_of_zeros(int n) {
    VolumeGeometry g;
    g.dims = Eigen::Vector3i(n, n, n);
    return Volume(g, DType::Float32);
}

TEST(CellCensus, SinglePositiveSampleGivesEightCellsOfConfiguration1) {
    // 3³ samples of 0 with the centre sample 1, iso ½: each of the 2³ = 8
    // cells has exactly that sample as its one positive corner → case 1,
    // one disk component, one diagonal point each.
    Volume v = cube_of_zeros(3);
    v.samples<float>()[v.view().index(1, 1, 1)] = 1.0f;
    const CensusResult r = cell_census(v.view(), {.isovalue = 0.5});
    EXPECT_EQ(r.stats.cells, 8u);
    EXPECT_EQ(r.stats.active_cells, 8u);
    EXPECT_EQ(r.per_configuration[configuration_index("1")], 8u);
    EXPECT_EQ(r.tunnel_cells, 0u);
    EXPECT_EQ(r.points_per_cell[1], 8u);
    EXPECT_EQ(r.stats.points, 8u);
}

TEST(CellCensus, TwoDiagonalSamplesInOneCellAreA4Point1Configuration) {
    // One cell, V0 and V6 at 1, others 0, iso ½: case 4, T = ±½ with a7 = 0.
    // f − iso = ½ − (u + v + w) + (uv + vw + uw) has one critical point, at
    // the centre, with positive lobes along (1,1,1) and value ½ − 3/2 + 3/4 =
    // −¼ < 0: no tube, 4.1.1, two single-point components.
    Volume v = cube_of_zeros(2);
    v.samples<float>()[v.view().index(0, 0, 0)] = 1.0f;
    v.samples<float>()[v.view().index(1, 1, 1)] = 1.0f;
    const CensusResult r = cell_census(v.view(), {.isovalue = 0.5});
    EXPECT_EQ(r.per_configuration[configuration_index("4.1.1")], 1u);
    EXPECT_EQ(r.points_per_cell[2], 1u);
}

TEST(CellCensus, ConstantVolumeHasNoActiveCells) {
    Volume v = cube_of_zeros(4);
    const CensusResult r = cell_census(v.view(), {.isovalue = 0.5});
    EXPECT_EQ(r.stats.cells, 27u);
    EXPECT_EQ(r.stats.active_cells, 0u);
    EXPECT_EQ(r.per_configuration[configuration_index("0")], 27u);
}

TEST(CellCensus, RejectsVolumesWithoutCells) {
    VolumeGeometry g;
    g.dims = Eigen::Vector3i(1, 4, 4);
    Volume v(g, DType::UInt8);
    EXPECT_THROW(cell_census(v.view()), InvalidInput);
}

}  // namespace
}  // namespace isoray
