// The coarse cone vertex fit (fit_leaf_cone.h), against independent
// oracles: the finest trilinear field evaluated directly from the samples,
// split_quads' smallest-angle cosine for the cone's triangles, and the
// leaf box as float32 rounds the vertex. Planes cut the leaf (their rim is
// exact), sampled as they are and quantized to integers (ties at samples).
#include "engine/adaptive/fit_leaf_cone.h"
#include "engine/adaptive/index_fine_surface.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "engine/detail/tie_depth.h"
#include "engine/mesh/split_quads.h"
#include "tests/support/volume_helpers.h"

namespace isoray {
namespace {

using Vec = Eigen::Vector3d;

constexpr int kDepth = 4;      // root side 16 finest cells
constexpr int kLeafSide = 8;   // the leaf: level 1, box [0, 8]³
constexpr double kMinDepth = 0.002;

struct Case {
    Volume volume;
    std::vector<detail::ConeChord> chords;
    Vec start = Vec::Zero();   // octree index space
    Vec normal = Vec::Zero();  // world, from ≥ iso toward < iso
    bool ok = false;
};

// The plane n·x = d (index space) sampled on 17³ points with `spacing`,
// quantized to integers of 4·(n·x − d) when `quantize`; iso 0. The rim is
// the plane's polygon on the leaf box, ordered so that each cone triangle
// faces along −∇f; the start is the surface point on the z line through
// the leaf's centre, by bisection on the trilinear field.
Case make_case(const Vec& n, double d, const Vec& spacing, bool quantize) {
    Case c;
    VolumeGeometry g;
    g.dims = Eigen::Vector3i::Constant(17);
    g.spacing_world = spacing;
    c.volume = Volume(g, DType::Float64);
    auto s = c.volume.samples<double>();
    for (int k = 0; k < 17; ++k)
        for (int j = 0; j < 17; ++j)
            for (int i = 0; i < 17; ++i) {
                const double f = 4.0 * (n.dot(Vec(i, j, k)) - d);
                s[c.volume.view().index(i, j, k)] = quantize ? std::round(f) : f;
            }
    const VolumeView v = c.volume.view();
    // Rim: the plane's crossings with the box's 12 edges.
    std::vector<Vec> rim;
    const double L = kLeafSide;
    for (int axis = 0; axis < 3; ++axis)
        for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b) {
                Vec p0 = Vec::Zero();
                p0[(axis + 1) % 3] = a * L;
                p0[(axis + 2) % 3] = b * L;
                Vec p1 = p0;
                p1[axis] = L;
                const double f0 = n.dot(p0) - d, f1 = n.dot(p1) - d;
                if ((f0 < 0) == (f1 < 0) || f0 == f1) continue;
                rim.push_back(p0 + f0 / (f0 - f1) * (p1 - p0));
            }
    if (rim.size() < 3) return c;
    Vec centre = Vec::Zero();
    for (const Vec& p : rim) centre += p;
    centre /= double(rim.size());
    const Vec down = -n.normalized();  // −∇f in index space
    const Vec e1 = (rim[0] - centre).normalized(), e2 = down.cross(e1);
    std::sort(rim.begin(), rim.end(), [&](const Vec& a, const Vec& b) {
        return std::atan2((a - centre).dot(e2), (a - centre).dot(e1)) <
               std::atan2((b - centre).dot(e2), (b - centre).dot(e1));
    });
    const auto world = [&](const Vec& x) { return v.to_world(x); };
    for (std::size_t i = 0; i < rim.size(); ++i)
        c.chords.push_back(detail::cone_chord(world(rim[i]), world(rim[(i + 1) % rim.size()])));
    // −∇f in world units: the index-space gradient divided by the spacing.
    c.normal = -n.cwiseQuotient(spacing);
    // Start: bisection on the trilinear field along z through (4, 4).
    double lo = 0, hi = L;
    const auto f_at = [&](double z) { return test::trilinear_value(v, world(Vec(4, 4, z))); };
    if ((f_at(lo) < 0) == (f_at(hi) < 0)) return c;
    for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        ((f_at(mid) < 0) == (f_at(lo) < 0) ? lo : hi) = mid;
    }
    c.start = Vec(4, 4, 0.5 * (lo + hi));
    c.ok = true;
    return c;
}

struct Oracle {
    int thin = 0;
    double worst = -1.0;
};

Oracle cone_oracle(const Vec& apex_world, const std::vector<detail::ConeChord>& chords) {
    const double fit = std::cos(kConeFitAngle * M_PI / 180.0);
    Oracle o;
    for (const auto& c : chords) {
        const double cosine = max_angle_cosine(apex_world, c.p, c.q);
        o.thin += cosine > fit;
        o.worst = std::max(o.worst, cosine);
    }
    return o;
}

struct Tally {
    int cases = 0, thin_starts = 0, moved = 0, fewer_thin = 0;
};

// The contract on one case: the vertex stays on the finest surface, inside
// the leaf by min_depth as float32 holds it, with every cone triangle
// facing along the normal, and its cone is no worse than the start's.
void check_case(const Case& c, Tally& t) {
    const VolumeView v = c.volume.view();
    const OctreeGridSampler grid(v, 0);
    const octree::CellKey key{1, {0, 0, 0}};
    const FitLeafConeResult r =
        fit_leaf_cone(grid, key, kDepth, c.chords, c.start, c.normal,
                      {.isovalue = 0.0, .min_depth = kMinDepth});
    ++t.cases;
    const Oracle before = cone_oracle(v.to_world(c.start), c.chords);
    EXPECT_EQ(r.before.thin, before.thin);
    t.thin_starts += before.thin > 0;
    if (!r.moved) {
        EXPECT_EQ(r.apex_index, c.start);
        return;
    }
    ++t.moved;
    const Vec apex = v.to_world(r.apex_index);
    // On the surface: |f| relative to the largest sample of the leaf.
    double scale = 0;
    for (double x : v.samples<double>()) scale = std::max(scale, std::abs(x));
    EXPECT_LE(std::abs(test::trilinear_value(v, apex)), 1e-12 * scale);
    const Vec rounded = detail::rounded_to_float32(apex).cwiseQuotient(v.geometry.spacing_world);
    for (int a = 0; a < 3; ++a) {
        EXPECT_GT(rounded[a], kMinDepth);
        EXPECT_LT(rounded[a], kLeafSide - kMinDepth);
    }
    for (const auto& ch : c.chords) EXPECT_GT((ch.p - apex).cross(ch.q - apex).dot(c.normal), 0.0);
    const Oracle after = cone_oracle(apex, c.chords);
    EXPECT_EQ(r.after.thin, after.thin);
    EXPECT_LE(after.thin, before.thin);
    if (after.thin == before.thin) {
        EXPECT_LT(after.worst, before.worst + 1e-12);
    }
    t.fewer_thin += after.thin < before.thin;
}

TEST(FitLeafCone, MovedVertexStaysExactInsideAndFacingWithANoWorseCone) {
    std::mt19937_64 rng(71);
    std::uniform_real_distribution<double> unit(-1.0, 1.0), offset(1.0, 7.0);
    Tally t;
    for (int i = 0; i < 3000; ++i) {
        // Mostly z-facing planes, so the z line through the centre meets
        // them; their rims vary from near-square to cut near a corner.
        const Vec n(0.8 * unit(rng), 0.8 * unit(rng), 1.0);
        const double d = n.dot(Vec(offset(rng), offset(rng), offset(rng)));
        const Vec spacing = i % 3 == 0 ? Vec(1.0, 1.5, 0.75) : Vec::Ones();
        const Case c = make_case(n, d, spacing, i % 2 == 1);
        if (!c.ok) continue;
        check_case(c, t);
    }
    RecordProperty("cases", t.cases);
    RecordProperty("thin_starts", t.thin_starts);
    RecordProperty("moved", t.moved);
    RecordProperty("fewer_thin", t.fewer_thin);
    EXPECT_GT(t.cases, 2000);
    EXPECT_GT(t.thin_starts, 200);
    // The search finds a better cone for most thin starts.
    EXPECT_GT(t.moved, t.thin_starts / 2);
    EXPECT_GT(t.fewer_thin, t.moved / 2);
}

// z = 7.62 + 0.05x − 0.05y rises above the leaf's top only near the corner
// (8, 0, 8), so the rim has a chord of 0.57 cells there, which the start,
// 5.6 cells away, sees at under 6°: the fit must move the vertex toward it.
Case corner_case() {
    return make_case(Vec(-0.05, 0.05, 1.0), 7.62, Vec::Ones(), false);
}

TEST(FitLeafCone, ShortChordNearACornerIsSeenFromNearby) {
    const Case c = corner_case();
    ASSERT_TRUE(c.ok);
    Tally t;
    check_case(c, t);
    ASSERT_EQ(t.thin_starts, 1);
    EXPECT_EQ(t.fewer_thin, 1);
    const OctreeGridSampler grid(c.volume.view(), 0);
    const FitLeafConeResult r = fit_leaf_cone(grid, {1, {0, 0, 0}}, kDepth, c.chords, c.start,
                                              c.normal, {.isovalue = 0.0, .min_depth = kMinDepth});
    EXPECT_LT(r.after.thin, r.before.thin);
    EXPECT_LT((r.apex_index - Vec(8, 0, 8)).norm(), (c.start - Vec(8, 0, 8)).norm());
}

// A start that the checks refuse (here: the start is 0.38 cells under the
// leaf's top, less than the min_depth asked) is kept as it is.
TEST(FitLeafCone, UnacceptableStartIsKept) {
    const Case c = corner_case();
    ASSERT_TRUE(c.ok);
    const OctreeGridSampler grid(c.volume.view(), 0);
    const FitLeafConeResult r = fit_leaf_cone(grid, {1, {0, 0, 0}}, kDepth, c.chords, c.start,
                                              c.normal, {.isovalue = 0.0, .min_depth = 0.5});
    EXPECT_FALSE(r.moved);
    EXPECT_EQ(r.apex_index, c.start);
    EXPECT_GT(r.before.thin, 0);
}

}  // namespace
}  // namespace isoray
