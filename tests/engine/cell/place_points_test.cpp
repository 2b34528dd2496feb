// Ray-intersection point placement: exactness, containment, component
// membership (checked against the lattice oracle), one point per disk
// component (P6 of docs/method.md), rings for tubes (P7), diagonal
// completeness (P5).
#include "engine/cell/place_points.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>

#include "engine/mesh/split_quads.h"

#include "tests/support/oracle_agreement.h"
#include "tests/support/place_points_checks.h"
#include "tests/support/random_cells.h"
#include "tests/support/trilinear_oracle.h"

namespace isoray {
namespace {

using testing::kFitDepth;
using testing::make;
using testing::Placed;

TEST(DiagonalCrossings, EveryComponentIsHitByAMainDiagonal) {
    // P5 (ii) of docs/method.md — a 100 % invariant.
    std::mt19937_64 rng(61);
    for (long long i = 0; i < 100000; ++i) {
        const CellValues t = testing::random_cell(rng, i);
        const Placed p = make(t);
        const DiagonalCrossings x = diagonal_crossings(t, p.topo);
        std::uint8_t hit = 0;
        for (int k = 0; k < x.count; ++k) hit |= std::uint8_t(1u << x.crossings[k].component);
        ASSERT_EQ(hit, (1u << p.topo.component_count) - 1)
            << testing::describe(t) << " " << p.topo.configuration_name();
        EXPECT_EQ(x.stats.unassigned_crossings, 0) << testing::describe(t);
    }
}

TEST(PlaceCellPoints, DiagonalModeGivesOnePointPerDiskComponentAndARingPerTube) {
    std::mt19937_64 rng(62);
    int tubes = 0, min_ring = 99;
    for (long long i = 0; i < 100000; ++i) {
        const CellValues t = testing::random_cell(rng, i);
        const Placed p = make(t);
        const CellPoints pts = place_cell_points(p.cell, p.topo, {.cell = std::uint64_t(i)});
        EXPECT_EQ(pts.stats.p6_fallbacks, 0) << testing::describe(t);
        std::array<int, kMaxComponents> per{};
        for (int k = 0; k < pts.count; ++k) {
            ++per[pts.points[k].component];
            EXPECT_EQ(pts.points[k].cell, std::uint64_t(i));
        }
        for (int c = 0; c < p.topo.component_count; ++c) {
            if (p.topo.components[c].loop_count == 1) {
                EXPECT_EQ(per[c], 1) << testing::describe(t);
            } else {
                ++tubes;
                min_ring = std::min(min_ring, per[c]);
                EXPECT_GE(per[c], 2) << testing::describe(t);
            }
        }
    }
    EXPECT_GT(tubes, 100);
    RecordProperty("tube_components", std::to_string(tubes));
    RecordProperty("smallest_ring", std::to_string(min_ring));
}

// A few thousand cells each (16 or 8 of every sign case); the 20 000-cell
// runs are in place_points_slow_test.cpp.
TEST(PlaceCellPoints, DiagonalPointsAreExactInTheCellAndOnTheirComponent) {
    testing::expect_diagonal_points_exact(testing::oracle_cell_count(4096));
}

TEST(PlaceCellPoints, ProjectedPointsAreExactInTheCellAndOnTheirComponent) {
    testing::expect_projected_points_exact(testing::oracle_cell_count(4096));
}

TEST(PlaceCellPoints, ConeFitPointsAreExactInTheCellAndOnTheirComponent) {
    testing::expect_cone_fit_points_exact(testing::oracle_cell_count(2048));
}

// The cone from a point over its loop's edge crossings, scored as the
// embedded mesh sees it (split_quads' smallest-angle cosine): the number of
// triangles under kConeFitAngle and the worst cosine.
std::pair<int, double> cone_of(const CellValues& t, const CellLoop& loop,
                               const Eigen::Vector3d& apex) {
    std::array<Eigen::Vector3d, 12> rim;
    for (int i = 0; i < loop.edge_count; ++i) {
        const int a = cube::kEdgeCorners[loop.edges[i]][0];
        const int b = cube::kEdgeCorners[loop.edges[i]][1];
        const double s = t[a] / (t[a] - t[b]);
        rim[i] = corner_position(a) + s * (corner_position(b) - corner_position(a));
    }
    const double fit = std::cos(kConeFitAngle * M_PI / 180.0);
    int thin = 0;
    double worst = -1.0;
    for (int i = 0; i < loop.edge_count; ++i) {
        const double c = max_angle_cosine(apex, rim[i], rim[(i + 1) % loop.edge_count]);
        thin += c > fit;
        worst = std::max(worst, c);
    }
    return {thin, worst};
}

// On random and quantized (tie) cells: the fit only touches cells with one
// component and one loop, only when their cone has a thin triangle, and
// never leaves the cone worse; on every other cell the points are the plain
// projected ones, bit for bit.
TEST(PlaceCellPoints, ConeFitNeverWorsensTheConeAndTouchesOnlyThinOneLoopCells) {
    std::mt19937_64 rng(69);
    std::uniform_int_distribution<int> level(0, 4);
    long long refits = 0, fewer_thin = 0, thin_before = 0, thin_after = 0;
    long long projected_refits = 0, diagonal_refits = 0;
    for (long long i = 0; i < 40000; ++i) {
        CellCorners c;
        if (i % 2) {
            c.value = testing::random_cell(rng, i);
        } else {
            for (double& x : c.value) x = level(rng);
            c.isovalue = 2.0;
        }
        const CellTopology topo = classify_cell(c);
        const CellValues t = relative_values(c);
        const PlacementMode mode = i % 4 < 2 ? PlacementMode::Projected : PlacementMode::Diagonal;
        const CellPoints plain = place_cell_points(c, topo, {.mode = mode});
        const CellPoints fit = place_cell_points(
            c, topo, {.mode = mode, .fit_cone = true, .cone_min_depth = kFitDepth});
        ASSERT_EQ(fit.count, plain.count) << testing::describe(t);
        const bool eligible = topo.component_count == 1 && topo.loop_count == 1 &&
                              !plain.points[0].is_fallback &&
                              plain.stats.projected_fallbacks == 0;
        for (int k = 0; k < plain.count; ++k) {
            const CellPoint& a = plain.points[k];
            const CellPoint& b = fit.points[k];
            if (!b.is_cone_fit) {
                EXPECT_EQ(a.p_local, b.p_local) << testing::describe(t);
                continue;
            }
            ++refits;
            ++(mode == PlacementMode::Diagonal ? diagonal_refits : projected_refits);
            ASSERT_TRUE(eligible) << testing::describe(t);
            const auto before = cone_of(t, topo.loops[0], a.p_local);
            const auto after = cone_of(t, topo.loops[0], b.p_local);
            ASSERT_GT(before.first, 0) << testing::describe(t);
            EXPECT_LE(after.first, before.first) << testing::describe(t);
            if (after.first == before.first) {
                EXPECT_LE(after.second, before.second + 1e-12) << testing::describe(t);
            }
            fewer_thin += after.first < before.first;
            thin_before += before.first;
            thin_after += after.first;
        }
        EXPECT_EQ(fit.stats.cone_refits, fit.count > 0 && fit.points[0].is_cone_fit ? 1 : 0);
    }
    EXPECT_GT(projected_refits, 500);
    EXPECT_GT(diagonal_refits, 500);
    EXPECT_GT(fewer_thin, refits / 4);
    RecordProperty("refits", std::to_string(refits));
    RecordProperty("thin_cone_triangles_before", std::to_string(thin_before));
    RecordProperty("thin_cone_triangles_after", std::to_string(thin_after));
}

TEST(PlaceCellPoints, ProjectedModeGivesOnePointPerLoop) {
    std::mt19937_64 rng(65);
    for (long long i = 0; i < 20000; ++i) {
        const CellValues t = testing::random_cell(rng, i);
        const Placed p = make(t);
        const CellPoints pts = place_cell_points(p.cell, p.topo, {.mode = PlacementMode::Projected});
        ASSERT_EQ(pts.count, p.topo.loop_count) << testing::describe(t);
        for (int k = 0; k < pts.count; ++k) EXPECT_EQ(pts.points[k].loop, k);
    }
}

// One CellPoints reused over a stream of cells (as dual_contour does) gives
// what a fresh one gives, cell by cell: nothing of an earlier cell leaks.
TEST(PlaceCellPoints, ReusedOutputEqualsAFreshOneOnEveryCell) {
    std::mt19937_64 rng(67);
    CellPoints reused;
    const auto same_point = [](const CellPoint& a, const CellPoint& b) {
        return a.p_local == b.p_local && a.ray_begin == b.ray_begin &&
               a.ray_end == b.ray_end && a.t == b.t && a.cell == b.cell &&
               a.component == b.component && a.loop == b.loop &&
               a.diagonal == b.diagonal && a.is_ring == b.is_ring &&
               a.is_fallback == b.is_fallback && a.is_cone_fit == b.is_cone_fit;
    };
    int multi = 0;
    for (long long i = 0; i < 20000; ++i) {
        const Placed p = make(testing::random_cell(rng, i));
        const auto mode =
            i % 2 ? PlacementMode::Projected : PlacementMode::Diagonal;
        const PlacementParams params{.mode = mode,
                                     .cell = std::uint64_t(i),
                                     .fit_cone = i % 4 == 1,
                                     .cone_min_depth = kFitDepth};
        const CellPoints fresh = place_cell_points(p.cell, p.topo, params);
        place_cell_points(p.cell, p.topo, params, reused);
        ASSERT_EQ(reused.count, fresh.count) << i;
        for (int k = 0; k < fresh.count; ++k)
            EXPECT_TRUE(same_point(reused.points[k], fresh.points[k])) << i;
        EXPECT_EQ(reused.stats.crossings, fresh.stats.crossings) << i;
        EXPECT_EQ(reused.stats.tangent_roots, fresh.stats.tangent_roots) << i;
        EXPECT_EQ(reused.stats.unassigned_crossings,
                  fresh.stats.unassigned_crossings) << i;
        EXPECT_EQ(reused.stats.p6_fallbacks, fresh.stats.p6_fallbacks) << i;
        EXPECT_EQ(reused.stats.projected_fallbacks,
                  fresh.stats.projected_fallbacks) << i;
        EXPECT_EQ(reused.stats.diagonal_fallbacks,
                  fresh.stats.diagonal_fallbacks) << i;
        EXPECT_EQ(reused.stats.cone_refits, fresh.stats.cone_refits) << i;
        multi += fresh.count > 1;
    }
    EXPECT_GT(multi, 1000);
}

TEST(PlaceCellPoints, IntegerTieCellsGiveExactPointsWithoutFallbacks) {
    std::mt19937_64 rng(66);
    std::uniform_int_distribution<int> d(0, 4);
    for (int n = 0; n < 30000; ++n) {
        CellCorners c;
        for (double& x : c.value) x = d(rng);
        c.isovalue = 2.0;
        const CellTopology topo = classify_cell(c);
        const CellValues t = relative_values(c);
        const double scale = std::max(value_scale(t), 1.0);
        for (auto mode : {PlacementMode::Diagonal, PlacementMode::Projected}) {
            const CellPoints pts = place_cell_points(c, topo, {.mode = mode});
            EXPECT_EQ(pts.stats.p6_fallbacks, 0) << testing::describe(t);
            for (int k = 0; k < pts.count; ++k)
                EXPECT_LE(std::abs(trilinear(t, pts.points[k].p_local)), 1e-12 * scale)
                    << testing::describe(t);
            std::uint8_t covered = 0;
            for (int k = 0; k < pts.count; ++k)
                covered |= std::uint8_t(1u << pts.points[k].component);
            EXPECT_EQ(covered, (1u << topo.component_count) - 1) << testing::describe(t);
        }
    }
}

TEST(PlaceCellPoints, TunnelRepresentativeRingIsAroundTheTube) {
    // 4.1.2 with V0, V6 positive: P7 — the three diagonals not joining
    // the positive corners cross the tube twice each; here the V0–V6
    // diagonal also leaves and re-enters the tube, so the ring has 8 points.
    const CellValues t = {8, -2, -6, -1, -2, -3, 7, -1};
    const Placed p = make(t);
    ASSERT_EQ(p.topo.configuration_name(), "4.1.2");
    const CellPoints pts = place_cell_points(p.cell, p.topo);
    EXPECT_EQ(pts.count, 8);
    std::array<int, 4> per_diagonal{};
    for (int k = 0; k < pts.count; ++k) {
        EXPECT_TRUE(pts.points[k].is_ring);
        EXPECT_EQ(pts.points[k].loop, -1);
        ++per_diagonal[pts.points[k].diagonal];
    }
    EXPECT_EQ(per_diagonal, (std::array<int, 4>{2, 2, 2, 2}));
}

}  // namespace
}  // namespace isoray
