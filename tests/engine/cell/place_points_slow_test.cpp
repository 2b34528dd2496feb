// place_points_test.cpp's oracle checks of placed points on more random
// cells (slow label): 20 000 each for the diagonal and projected
// placements, 10 000 for each cone fit.

#include <gtest/gtest.h>

#include "tests/support/place_points_checks.h"

namespace isoray {
namespace {

TEST(PlaceCellPoints, DiagonalPointsOfTwentyThousandCellsAreExactInTheCellAndOnTheirComponent) {
    testing::expect_diagonal_points_exact(testing::oracle_cell_count(20000));
}

TEST(PlaceCellPoints, ProjectedPointsOfTwentyThousandCellsAreExactInTheCellAndOnTheirComponent) {
    testing::expect_projected_points_exact(testing::oracle_cell_count(20000));
}

TEST(PlaceCellPoints, ConeFitPointsOfTenThousandCellsAreExactInTheCellAndOnTheirComponent) {
    testing::expect_cone_fit_points_exact(testing::oracle_cell_count(10000));
}

}  // namespace
}  // namespace isoray
