// The quad split shared by the dual meshers: the diagonal rule against its
// definition and against smallest angles measured with acos, and where the
// triangles go.
#include "engine/mesh/split_quads.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

namespace isoray {
namespace {

using Eigen::Vector3d;

// A random quad; every fourth one degenerate (a repeated or collinear
// vertex), where zero-length edges and zero angles occur.
std::array<Vector3d, 4> random_quad(std::mt19937_64& rng, int n) {
    std::uniform_real_distribution<double> d(-1.0, 1.0);
    std::array<Vector3d, 4> q;
    for (auto& p : q) p = {d(rng), d(rng), d(rng)};
    if (n % 4 == 1) q[2] = q[1];
    if (n % 4 == 2) q[3] = 0.5 * (q[0] + q[2]);
    return q;
}

double smallest_angle(const Vector3d& a, const Vector3d& b, const Vector3d& c) {
    const auto angle = [](const Vector3d& p, const Vector3d& q, const Vector3d& r) {
        const Vector3d u = q - p, v = r - p;
        if (u.norm() == 0 || v.norm() == 0) return 0.0;
        return std::acos(std::clamp(u.dot(v) / (u.norm() * v.norm()), -1.0, 1.0));
    };
    return std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)});
}

// max_angle_cosine takes the angle facing the shortest edge only; against
// all three angles measured with acos.
TEST(SplitQuads, TriangleScoreIsTheCosineOfItsSmallestAngle) {
    std::mt19937_64 rng(2);
    for (int n = 0; n < 200000; ++n) {
        const auto q = random_quad(rng, n);
        EXPECT_NEAR(max_angle_cosine(q[0], q[1], q[2]),
                    std::cos(smallest_angle(q[0], q[1], q[2])), 1e-12)
            << n;
        EXPECT_NEAR(max_angle_cosine(q[1], q[3], q[0]),
                    std::cos(smallest_angle(q[1], q[3], q[0])), 1e-12)
            << n;
    }
}

TEST(SplitQuads, DiagonalRuleEqualsItsDefinitionBitForBit) {
    std::mt19937_64 rng(3);
    for (int n = 0; n < 200000; ++n) {
        const auto q = random_quad(rng, n);
        const bool defined =
            std::max(max_angle_cosine(q[0], q[1], q[2]), max_angle_cosine(q[0], q[2], q[3])) <=
            std::max(max_angle_cosine(q[1], q[2], q[3]), max_angle_cosine(q[1], q[3], q[0]));
        ASSERT_EQ(splits_along_ac(q[0], q[1], q[2], q[3]), defined) << n;
    }
}

TEST(SplitQuads, ChosenDiagonalHasTheLargerSmallestAngle) {
    std::mt19937_64 rng(4);
    for (int n = 0; n < 50000; ++n) {
        const auto q = random_quad(rng, n);
        const double ac = std::min(smallest_angle(q[0], q[1], q[2]),
                                   smallest_angle(q[0], q[2], q[3]));
        const double bd = std::min(smallest_angle(q[1], q[2], q[3]),
                                   smallest_angle(q[1], q[3], q[0]));
        // Cosine and acos round differently: allow 1e-9 rad of slack.
        if (splits_along_ac(q[0], q[1], q[2], q[3]))
            EXPECT_GE(ac, bd - 1e-9) << n;
        else
            EXPECT_GE(bd, ac - 1e-9) << n;
    }
}

TEST(SplitQuads, QuadTrianglesFollowTheExistingOnesInQuadOrderAndKeepOrientation) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> d(-1.0, 1.0);
    IndexedMesh m;
    for (int i = 0; i < 40; ++i) m.points_world.push_back({d(rng), d(rng), d(rng)});
    m.triangles = {{0, 1, 2}, {3, 4, 5}};
    for (std::uint32_t i = 0; i + 3 < 40; i += 4) m.quads.push_back({i, i + 1, i + 2, i + 3});
    const auto quads = m.quads;
    split_quads(m, ExecutionPolicy::Sequential);
    ASSERT_TRUE(m.quads.empty());
    ASSERT_EQ(m.triangles.size(), 2 + 2 * quads.size());
    EXPECT_EQ(m.triangles[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
    EXPECT_EQ(m.triangles[1], (std::array<std::uint32_t, 3>{3, 4, 5}));
    for (std::size_t q = 0; q < quads.size(); ++q) {
        const auto& v = quads[q];
        const bool ac = splits_along_ac(m.points_world[v[0]], m.points_world[v[1]],
                                        m.points_world[v[2]], m.points_world[v[3]]);
        const auto& t0 = m.triangles[2 + 2 * q];
        const auto& t1 = m.triangles[3 + 2 * q];
        if (ac) {
            EXPECT_EQ(t0, (std::array<std::uint32_t, 3>{v[0], v[1], v[2]}));
            EXPECT_EQ(t1, (std::array<std::uint32_t, 3>{v[0], v[2], v[3]}));
        } else {
            EXPECT_EQ(t0, (std::array<std::uint32_t, 3>{v[1], v[2], v[3]}));
            EXPECT_EQ(t1, (std::array<std::uint32_t, 3>{v[1], v[3], v[0]}));
        }
    }
}

TEST(SplitQuads, ParallelAndSequentialSplitsAreIdentical) {
    std::mt19937_64 rng(6);
    std::uniform_real_distribution<double> d(-1.0, 1.0);
    IndexedMesh m;
    for (int i = 0; i < 40000; ++i) m.points_world.push_back({d(rng), d(rng), d(rng)});
    for (std::uint32_t i = 0; i + 3 < 40000; i += 4) m.quads.push_back({i, i + 1, i + 2, i + 3});
    IndexedMesh s = m;
    split_quads(m, ExecutionPolicy::Parallel);
    split_quads(s, ExecutionPolicy::Sequential);
    EXPECT_EQ(m.triangles, s.triangles);
}

TEST(SplitQuads, AppendingFromSeparateQuadsEqualsSplittingTheMesh) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> d(-1.0, 1.0);
    IndexedMesh m;
    for (int i = 0; i < 20000; ++i) m.points_world.push_back({d(rng), d(rng), d(rng)});
    m.triangles = {{0, 1, 2}};
    for (std::uint32_t i = 0; i + 3 < 20000; i += 4) m.quads.push_back({i, i + 1, i + 2, i + 3});
    const auto quads = m.quads;
    std::vector<std::array<std::uint32_t, 3>> appended = m.triangles;
    append_split_quads(m.points_world, quads, appended);
    split_quads(m);
    EXPECT_EQ(appended, m.triangles);
}

}  // namespace
}  // namespace isoray
