#pragma once
//! \file
//! \brief Placed points of random cells checked for exactness, containment
//! and component membership against the lattice oracle (place_points_test
//! on a few thousand cells, place_points_slow_test on more).

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <string>

#include "engine/cell/classify_cell.h"
#include "engine/cell/place_points.h"
#include "tests/support/oracle_agreement.h"
#include "tests/support/random_cells.h"
#include "tests/support/trilinear_oracle.h"

namespace isoray::testing {

struct Placed {
    CellCorners cell;
    CellTopology topo;
};

inline Placed make(const CellValues& t) {
    Placed p;
    p.cell.value = t;
    p.topo = classify_cell(p.cell);
    return p;
}

// The cone fit's least depth in these tests (cell units).
inline constexpr double kFitDepth = 0.002;

// Exact: |f(p) − iso| ≤ 1e-12·max|T| by the trilinear interpolant at the
// 3-D point; inside the closed cell; and on the claimed component: the
// oracle's lattice regions just off the surface on both sides (along ∇f)
// are the component's two regions.
inline void check_points(PlacementMode mode, std::uint64_t seed, long long cells,
                         int* fallbacks_out, bool fit_cone = false) {
    std::mt19937_64 rng(seed);
    oracle::TrilinearOracle oracle;
    long long checked = 0, points = 0, fitted = 0;
    int fallbacks = 0;
    double worst = 0.0;
    for (long long i = 0; i < cells; ++i) {
        const CellValues t = random_cell(rng, i);
        const Placed p = make(t);
        const CellPoints pts = place_cell_points(
            p.cell, p.topo, {.mode = mode, .fit_cone = fit_cone, .cone_min_depth = kFitDepth});
        fallbacks += pts.stats.projected_fallbacks;
        EXPECT_EQ(pts.stats.diagonal_fallbacks, 0) << describe(t);
        const double scale = value_scale(t);
        const TrilinearMonomials m = trilinear_monomials(t);
        const oracle::OracleResult r = oracle.run(t);
        const bool use_oracle = !r.is_skipped && !r.is_artefact;
        std::array<int, 16> corner_of{};
        for (int c = 7; c >= 0; --c) corner_of[r.corner_region[c]] = c;
        for (int k = 0; k < pts.count; ++k) {
            const CellPoint& q = pts.points[k];
            ++points;
            const double res = std::abs(trilinear(t, q.p_local)) / scale;
            worst = std::max(worst, res);
            ASSERT_LE(res, 1e-12) << describe(t);
            for (int a = 0; a < 3; ++a) {
                ASSERT_GE(q.p_local[a], 0.0);
                ASSERT_LE(q.p_local[a], 1.0);
            }
            ASSERT_LE((q.ray_begin + q.t * (q.ray_end - q.ray_begin) - q.p_local).norm(), 1e-15);
            if (q.is_cone_fit) {
                ++fitted;
                for (int a = 0; a < 3; ++a) {
                    ASSERT_GE(q.p_local[a], kFitDepth) << describe(t);
                    ASSERT_LE(q.p_local[a], 1.0 - kFitDepth) << describe(t);
                }
            }
            ASSERT_GE(q.component, 0);
            if (!q.is_ring) {
                EXPECT_GE(q.loop, 0);
                EXPECT_EQ(p.topo.loops[q.loop].component, q.component);
            }
            if (!use_oracle) continue;
            const Eigen::Vector3d g = trilinear_gradient(m, q.p_local);
            if (g.norm() == 0.0) continue;
            const Eigen::Vector3d n = g.normalized();
            constexpr double h = 2.5 / 64;  // 2.5 lattice spacings
            const Eigen::Vector3d up = (q.p_local + h * n).cwiseMax(0.0).cwiseMin(1.0);
            const Eigen::Vector3d down = (q.p_local - h * n).cwiseMax(0.0).cwiseMin(1.0);
            // Only where the offsets stay on their own side of this sheet.
            if (trilinear(t, up) < 0.0 || trilinear(t, down) >= 0.0) continue;
            const int lu = oracle.region_near(up.x(), up.y(), up.z());
            const int ld = oracle.region_near(down.x(), down.y(), down.z());
            if (lu < 0 || ld < 0) continue;
            const int ru = p.topo.corner_region[corner_of[lu]];
            const int rd = p.topo.corner_region[corner_of[ld]];
            const CellComponent& comp = p.topo.components[q.component];
            // The probes may cross a second, nearby sheet; only judge points
            // whose probes land in regions of the right signs.
            if (!(p.topo.positive_region_mask >> ru & 1) ||
                (p.topo.positive_region_mask >> rd & 1))
                continue;
            ++checked;
            EXPECT_EQ(ru, comp.positive_region) << describe(t);
            EXPECT_EQ(rd, comp.negative_region) << describe(t);
        }
    }
    EXPECT_GT(checked, points / 2);
    if (fit_cone) {
        EXPECT_GT(fitted, points / 100);
    }
    ::testing::Test::RecordProperty("points", std::to_string(points));
    ::testing::Test::RecordProperty("oracle_checked", std::to_string(checked));
    ::testing::Test::RecordProperty("worst_relative_residual", std::to_string(worst));
    if (fallbacks_out) *fallbacks_out = fallbacks;
}

//! The three placements' checks, each on its own seed: diagonal; projected,
//! with fallbacks under a tenth of the cells; the cone fit after each.
inline void expect_diagonal_points_exact(long long cells) {
    check_points(PlacementMode::Diagonal, 63, cells, nullptr);
}

inline void expect_projected_points_exact(long long cells) {
    int fallbacks = 0;
    check_points(PlacementMode::Projected, 64, cells, &fallbacks);
    ::testing::Test::RecordProperty("projected_fallbacks", std::to_string(fallbacks));
    EXPECT_LT(fallbacks, cells / 10);
}

inline void expect_cone_fit_points_exact(long long cells) {
    int fallbacks = 0;
    check_points(PlacementMode::Projected, 68, cells, &fallbacks, true);
    check_points(PlacementMode::Diagonal, 70, cells, nullptr, true);
}

}  // namespace isoray::testing
