// Properties of the diagonal cubic and its root solver (GRAPP 2006, Eq. 4
// and Table 1).
#include "engine/cell/solve_cubic.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "engine/cell/cell_field.h"

namespace isoray {
namespace {

int opposite(int corner) {
    const auto& o = cube::kCornerOffset[corner];
    return cube::corner_at(1 - o[0], 1 - o[1], 1 - o[2]);
}

CellValues random_cell(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> d(-1.0, 1.0);
    CellValues t;
    for (double& x : t) x = d(rng);
    return t;
}

Cubic from_roots(double scale, std::initializer_list<double> roots) {
    CubicPowerForm p{{scale, 0.0, 0.0, 0.0}};
    for (double r : roots) {
        CubicPowerForm q{};
        for (int i = 0; i < 3; ++i) {
            q.g[i + 1] += p.g[i];
            q.g[i] -= r * p.g[i];
        }
        p = q;
    }
    return from_power_form(p);
}

TEST(DiagonalCubic, PaperTableCoefficientsForV0V6) {
    std::mt19937_64 rng(1);
    for (int n = 0; n < 1000; ++n) {
        const CellValues t = random_cell(rng);
        const CubicPowerForm p = to_power_form(diagonal_cubic(t, 0));
        // The diagonal V0→V6 (GRAPP 2006, Eq. 4).
        EXPECT_NEAR(p.g[3],
                    -t[0] + t[1] - t[2] + t[3] + t[4] - t[5] + t[6] - t[7],
                    1e-14);
        EXPECT_NEAR(p.g[2],
                    3 * t[0] - 2 * t[1] + t[2] - 2 * t[3] - 2 * t[4] + t[5] +
                        t[7],
                    1e-14);
        EXPECT_NEAR(p.g[1], t[1] + t[3] + t[4] - 3 * t[0], 1e-14);
        EXPECT_DOUBLE_EQ(p.g[0], t[0]);
    }
}

TEST(DiagonalCubic, SRuleEqualsTrilinearAlongEveryMainDiagonal) {
    std::mt19937_64 rng(2);
    for (int n = 0; n < 2000; ++n) {
        const CellValues t = random_cell(rng);
        const TrilinearMonomials m = trilinear_monomials(t);
        for (int v = 0; v < 8; ++v) {
            const Cubic c = diagonal_cubic(t, v);
            const Cubic s = segment_cubic(m, corner_position(v),
                                          corner_position(opposite(v)));
            for (int k = 0; k < 4; ++k) EXPECT_NEAR(c.s[k], s.s[k], 1e-13);
            EXPECT_DOUBLE_EQ(evaluate(c, 0.0), t[v]);
            EXPECT_DOUBLE_EQ(evaluate(c, 1.0), t[opposite(v)]);
            for (double x : {0.1, 0.37, 0.5, 0.81}) {
                const Eigen::Vector3d p =
                    corner_position(v) +
                    x * (corner_position(opposite(v)) - corner_position(v));
                EXPECT_NEAR(evaluate(c, x), trilinear(t, p), 1e-14);
            }
        }
    }
}

// Any segment, in or beyond the cell, any direction: the cubic is f − iso
// along it (checked against nested interpolation, which shares no code).
TEST(SegmentCubic, EqualsTrilinearAlongRandomSegments) {
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> coord(-0.5, 1.5);
    for (int n = 0; n < 5000; ++n) {
        const CellValues t = random_cell(rng);
        const TrilinearMonomials m = trilinear_monomials(t);
        const Eigen::Vector3d a(coord(rng), coord(rng), coord(rng));
        Eigen::Vector3d b(coord(rng), coord(rng), coord(rng));
        if (n % 5 == 0) b[n / 5 % 3] = a[n / 5 % 3];  // parallel to a face
        const Cubic c = segment_cubic(m, a, b);
        double scale = 0.0;
        for (double x : t) scale = std::max(scale, std::abs(x));
        for (double x : {0.0, 0.23, 0.5, 0.77, 1.0})
            EXPECT_NEAR(evaluate(c, x), trilinear(t, a + x * (b - a)), 1e-13 * scale);
    }
}

TEST(DiagonalCubic, LeadingCoefficientIsPlusMinusA7OnAllDiagonals) {
    std::mt19937_64 rng(3);
    for (int n = 0; n < 200; ++n) {
        const CellValues t = random_cell(rng);
        const double a7 = trilinear_monomials(t).a[7];
        EXPECT_NEAR(to_power_form(diagonal_cubic(t, 0)).g[3], a7, 1e-14);
        EXPECT_NEAR(to_power_form(diagonal_cubic(t, 2)).g[3], a7, 1e-14);
        EXPECT_NEAR(to_power_form(diagonal_cubic(t, 1)).g[3], -a7, 1e-14);
        EXPECT_NEAR(to_power_form(diagonal_cubic(t, 3)).g[3], -a7, 1e-14);
    }
}

TEST(SolveCubic, ThreeKnownSimpleRootsAreFoundExactly) {
    const Cubic c = from_roots(2.0, {0.2, 0.5, 0.7});
    const CubicRoots r = solve_cubic(c);
    ASSERT_EQ(r.count, 3);
    EXPECT_NEAR(r.t[0], 0.2, 1e-15);
    EXPECT_NEAR(r.t[1], 0.5, 1e-15);
    EXPECT_NEAR(r.t[2], 0.7, 1e-15);
    const CubicRoots n = solve_cubic(c, {.method = CubicMethod::Nickalls});
    ASSERT_EQ(n.count, 3);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(n.t[i], r.t[i], 1e-14);
}

TEST(SolveCubic, TangencyFromBelowCountsTwiceFromAboveNever) {
    // −(t − ½)²: touches 0 from below; with p → p + 0⁺ it has two roots.
    const Cubic below = from_power_form({{-0.25, 1.0, -1.0, 0.0}});
    const CubicRoots r = solve_cubic(below);
    ASSERT_EQ(r.count, 2);
    EXPECT_DOUBLE_EQ(r.t[0], 0.5);
    EXPECT_DOUBLE_EQ(r.t[1], 0.5);
    const Cubic above = from_power_form({{0.25, -1.0, 1.0, 0.0}});
    EXPECT_EQ(solve_cubic(above).count, 0);
    // A cubic tangency: −(t − ½)²(t − 2) ≥ 0 near ½ from above → 0 crossings
    // in [0, 1]... with p(0) = 0.5 > 0 and p(1) = 0.25 > 0.
    const Cubic cubic_touch = from_roots(-1.0, {0.5, 0.5, 2.0});
    EXPECT_EQ(solve_cubic(cubic_touch).count, 0);
    const Cubic cubic_touch_below = from_roots(1.0, {0.5, 0.5, 2.0});
    EXPECT_EQ(solve_cubic(cubic_touch_below).count, 2);
}

TEST(SolveCubic, QuadraticLinearAndConstantDegenerations) {
    const CubicRoots q = solve_cubic(from_roots(3.0, {0.25, 0.75}));
    ASSERT_EQ(q.count, 2);
    EXPECT_NEAR(q.t[0], 0.25, 1e-15);
    EXPECT_NEAR(q.t[1], 0.75, 1e-15);
    const CubicRoots l = solve_cubic(from_roots(-1.0, {0.3}));
    ASSERT_EQ(l.count, 1);
    EXPECT_NEAR(l.t[0], 0.3, 1e-15);
    EXPECT_EQ(solve_cubic(Cubic{}).count, 0);  // p ≡ 0 is positive everywhere
    EXPECT_EQ(solve_cubic(from_power_form({{1.0, 0, 0, 0}})).count, 0);
    for (auto method : {CubicMethod::Isolation, CubicMethod::Nickalls}) {
        EXPECT_EQ(solve_cubic(from_roots(3.0, {0.25, 0.75}), {.method = method})
                      .count,
                  2);
        EXPECT_EQ(solve_cubic(from_roots(-1.0, {0.3}), {.method = method}).count,
                  1);
    }
}

TEST(SolveCubic, RootAtAnEndFollowsThePerturbedSign) {
    // p(0) = 0 then decreasing: 0 counts positive, so the sign change is at 0.
    const CubicRoots down = solve_cubic(from_roots(-1.0, {0.0}));
    ASSERT_EQ(down.count, 1);
    EXPECT_EQ(down.t[0], 0.0);
    EXPECT_EQ(solve_cubic(from_roots(1.0, {0.0})).count, 0);
    // p(1) = 0 approached from below: negative → positive at t = 1.
    const CubicRoots up = solve_cubic(from_roots(1.0, {1.0}));
    ASSERT_EQ(up.count, 1);
    EXPECT_EQ(up.t[0], 1.0);
}

TEST(SolveCubic, EndValueOverridesDecideTheParity) {
    const Cubic c = from_roots(1.0, {0.5});  // crosses at the split point
    EXPECT_EQ(solve_cubic(c, {.lo = 0.0, .hi = 0.5}).count, 1);
    EXPECT_EQ(solve_cubic(c, {.lo = 0.5, .hi = 1.0}).count, 0);
    EXPECT_EQ(solve_cubic(c, {.lo = 0.0, .hi = 0.5, .value_at_hi = -1e-300})
                  .count,
              0);
}

// The exactness contract: |f(p) − iso| ≤ 1e-12 · max|T| at every root, with
// f evaluated by the trilinear interpolant at the 3-D point (not by the
// cubic), and root counts matching the end signs' parity (P2 of docs/method.md).
TEST(SolveCubic, DiagonalRootsAreExactToDoublePrecision) {
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> mag(-3.0, 3.0);
    double worst_isolation = 0.0, worst_nickalls = 0.0;
    int count_mismatch = 0, total_roots = 0;
    for (int n = 0; n < 50000; ++n) {
        CellValues t = random_cell(rng);
        const double scale_exp = std::pow(10.0, mag(rng));
        for (double& x : t) x *= scale_exp;
        const double scale = value_scale(t);
        for (int v = 0; v < 4; ++v) {
            const Cubic c = diagonal_cubic(t, v);
            const Eigen::Vector3d a = corner_position(v);
            const Eigen::Vector3d b = corner_position(opposite(v));
            const CubicRoots r = solve_cubic(c);
            EXPECT_EQ(r.count % 2, (t[v] >= 0) != (t[opposite(v)] >= 0));
            total_roots += r.count;
            for (int i = 0; i < r.count; ++i) {
                ASSERT_GE(r.t[i], 0.0);
                ASSERT_LE(r.t[i], 1.0);
                if (i > 0) {
                    ASSERT_LE(r.t[i - 1], r.t[i]);
                }
                const double res =
                    std::abs(trilinear(t, a + r.t[i] * (b - a))) / scale;
                worst_isolation = std::max(worst_isolation, res);
            }
            const CubicRoots k = solve_cubic(c, {.method = CubicMethod::Nickalls});
            count_mismatch += k.count != r.count;
            for (int i = 0; i < k.count; ++i)
                worst_nickalls = std::max(
                    worst_nickalls,
                    std::abs(trilinear(t, a + k.t[i] * (b - a))) / scale);
        }
    }
    RecordProperty("worst_relative_residual_isolation",
                   std::to_string(worst_isolation));
    RecordProperty("worst_relative_residual_nickalls",
                   std::to_string(worst_nickalls));
    RecordProperty("nickalls_count_mismatches", count_mismatch);
    RecordProperty("roots", total_roots);
    EXPECT_LE(worst_isolation, 1e-12);
    // Closed form plus two Newton steps is also exact on generic cubics; its
    // count may differ only on near-tangencies, which random cells rarely hit.
    EXPECT_LE(worst_nickalls, 1e-12);
    EXPECT_LE(count_mismatch, 20);
}

// Refinement stops once the Newton step is a few ulps: the roots must still
// be as accurate as double evaluation allows. Oracle: Newton in long double
// on the same (rounded) coefficients, from the known root; the bound is a
// few ulps plus the evaluation noise 8·eps·Σ|S_k| over |p'(t*)|.
TEST(SolveCubic, IsolationRootsAreAsAccurateAsDoubleEvaluationAllows) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> root(0.02, 0.98);
    std::uniform_real_distribution<double> mag(-3.0, 3.0);
    constexpr double eps = std::numeric_limits<double>::epsilon();
    int checked = 0;
    for (int n = 0; n < 20000; ++n) {
        std::array<double, 3> r{root(rng), root(rng), root(rng)};
        std::sort(r.begin(), r.end());
        if (r[1] - r[0] < 1e-3 || r[2] - r[1] < 1e-3) continue;
        const double scale = std::pow(10.0, mag(rng)) * (n % 2 ? 1.0 : -1.0);
        const Cubic c = from_roots(scale, {r[0], r[1], r[2]});
        const CubicRoots got = solve_cubic(c);
        ASSERT_EQ(got.count, 3);
        const auto p = [&](long double t) {
            const long double u = 1.0L - t;
            return c.s[0] * u * u * u + c.s[1] * t * u * u +
                   c.s[2] * t * t * u + c.s[3] * t * t * t;
        };
        const auto dp = [&](long double t) {
            const long double u = 1.0L - t;
            return (c.s[1] - 3.0L * c.s[0]) * u * u +
                   2.0L * (c.s[2] - c.s[1]) * u * t +
                   (3.0L * c.s[3] - c.s[2]) * t * t;
        };
        const double noise = 8 * eps *
                             (std::abs(c.s[0]) + std::abs(c.s[1]) +
                              std::abs(c.s[2]) + std::abs(c.s[3]));
        for (int i = 0; i < 3; ++i) {
            long double x = r[std::size_t(i)];
            for (int it = 0; it < 8; ++it) x -= p(x) / dp(x);
            const double bound =
                64 * eps + noise / std::abs(double(dp(x)));
            EXPECT_LE(std::abs(got.t[std::size_t(i)] - double(x)), bound)
                << "root " << i << " of " << r[0] << ", " << r[1] << ", "
                << r[2] << " scale " << scale;
            ++checked;
        }
    }
    EXPECT_GT(checked, 30000);
}

TEST(SolveCubic, CountEqualsSignChangesOfADenseSample) {
    std::mt19937_64 rng(5);
    int checked = 0;
    for (int n = 0; n < 3000; ++n) {
        const CellValues t = random_cell(rng);
        for (int v = 0; v < 4; ++v) {
            const Cubic c = diagonal_cubic(t, v);
            constexpr int kSamples = 2000;
            int changes = 0;
            double min_abs = std::abs(evaluate(c, 0.0));
            bool prev = evaluate(c, 0.0) >= 0;
            for (int i = 1; i <= kSamples; ++i) {
                const double f = evaluate(c, double(i) / kSamples);
                min_abs = std::min(min_abs, std::abs(f));
                changes += (f >= 0) != prev;
                prev = f >= 0;
            }
            // A root pair closer than the sample spacing would be missed.
            const CubicRoots r = solve_cubic(c);
            bool close_pair = false;
            for (int i = 1; i < r.count; ++i)
                close_pair |= r.t[i] - r.t[i - 1] < 2.0 / kSamples;
            if (close_pair) continue;
            ++checked;
            EXPECT_EQ(r.count, changes);
        }
    }
    EXPECT_GT(checked, 11000);
}

// Cubics whose end values share a sign (two roots or none inside), on
// random sub-intervals: the count still equals the dense sample's sign
// changes, and a cubic whose four S coefficients share a sign has none.
TEST(SolveCubic, SameSignEndsCountEqualsSignChangesOnSubIntervals) {
    std::mt19937_64 rng(8);
    std::uniform_real_distribution<double> d(-1.0, 1.0), u(0.0, 1.0);
    int checked = 0, hull_cases = 0, with_roots = 0;
    for (int n = 0; n < 20000; ++n) {
        Cubic c;
        const double sign = d(rng) < 0 ? -1.0 : 1.0;
        c.s = {sign * u(rng), 3.0 * d(rng), 3.0 * d(rng), sign * u(rng)};
        double lo = u(rng), hi = u(rng);
        if (lo > hi) std::swap(lo, hi);
        if (n % 4 == 0) lo = 0.0, hi = 1.0;
        if (!(hi - lo > 1e-3)) continue;
        constexpr int kSamples = 2000;
        int changes = 0;
        bool prev = evaluate(c, lo) >= 0;
        for (int i = 1; i <= kSamples; ++i) {
            const double f = evaluate(c, lo + (hi - lo) * double(i) / kSamples);
            changes += (f >= 0) != prev;
            prev = f >= 0;
        }
        const CubicRoots r = solve_cubic(c, {.lo = lo, .hi = hi});
        bool close_pair = false;
        for (int i = 1; i < r.count; ++i)
            close_pair |= r.t[i] - r.t[i - 1] < 2.0 * (hi - lo) / kSamples;
        if (close_pair) continue;
        ++checked;
        EXPECT_EQ(r.count, changes) << n;
        const bool hull = std::all_of(c.s.begin(), c.s.end(),
                                      [](double x) { return x >= 0; }) ||
                          std::all_of(c.s.begin(), c.s.end(),
                                      [](double x) { return x < 0; });
        if (hull) {
            ++hull_cases;
            EXPECT_EQ(r.count, 0) << n;
        }
        with_roots += r.count > 0;
    }
    EXPECT_GT(checked, 15000);
    EXPECT_GT(hull_cases, 1000);
    EXPECT_GT(with_roots, 1000);
}

TEST(SolveCubic, IntegerTieCellsAreExact) {
    // Integer corner values with an integer iso equal to some of them.
    std::mt19937_64 rng(6);
    std::uniform_int_distribution<int> d(0, 4);
    for (int n = 0; n < 20000; ++n) {
        CellCorners cell;
        for (double& x : cell.value) x = d(rng);
        cell.isovalue = 2.0;
        const CellValues t = relative_values(cell);
        const double scale = std::max(value_scale(t), 1.0);
        for (int v = 0; v < 4; ++v) {
            const CubicRoots r = solve_cubic(diagonal_cubic(t, v));
            EXPECT_EQ(r.count % 2, (t[v] >= 0) != (t[opposite(v)] >= 0));
            for (int i = 0; i < r.count; ++i) {
                const Eigen::Vector3d p =
                    corner_position(v) +
                    r.t[i] * (corner_position(opposite(v)) - corner_position(v));
                EXPECT_LE(std::abs(trilinear(t, p)), 1e-12 * scale);
            }
        }
    }
}

}  // namespace
}  // namespace isoray
