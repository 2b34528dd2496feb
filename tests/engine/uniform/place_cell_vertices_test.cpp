// Per-cell vertex placement (engine/uniform/place_cell_vertices.h), checked
// cell by cell against the trilinear field evaluated here from its own
// formula: over every sign case with four magnitude distributions and over
// quantized (tie) cells whose corners sit at the isovalue, each vertex lies
// strictly inside its cell, exactly on the surface f = iso (or, for a tie
// vertex, on the perturbed surface |f − iso| ≤ 1e-3·max|T| the tie ladder
// uses), apart from the cell's other vertices; embedded placement keeps
// every vertex tie_depth deep unless it counts it shallow; a reused output
// gives what a fresh one does; unfolding never worsens the inner faces.

#include "engine/uniform/place_cell_vertices.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "tests/support/random_cells.h"

namespace isoray::detail {
namespace {

// f − iso at a cell-local point, by the trilinear formula (cube.h corner
// order: V0 (0,0,0), V1 (1,0,0), V2 (1,1,0), V3 (0,1,0), then z = 1).
double field(const CellValues& t, const Eigen::Vector3d& p) {
    const double x = p.x(), y = p.y(), z = p.z();
    const auto mix = [](double a, double b, double s) { return a + s * (b - a); };
    const double bottom = mix(mix(t[0], t[1], x), mix(t[3], t[2], x), y);
    const double top = mix(mix(t[4], t[5], x), mix(t[7], t[6], x), y);
    return mix(bottom, top, z);
}

Eigen::Vector3d gradient(const CellValues& t, const Eigen::Vector3d& p) {
    constexpr double h = 1e-6;
    Eigen::Vector3d g;
    for (int a = 0; a < 3; ++a) {
        Eigen::Vector3d lo = p, hi = p;
        lo[a] -= h;
        hi[a] += h;
        g[a] = (field(t, hi) - field(t, lo)) / (2 * h);
    }
    return g;
}

double scale_of(const CellValues& t) {
    double s = 0.0;
    for (double x : t) s = std::max(s, std::abs(x));
    return s;
}

PlannedCell planned(const CellValues& values, bool embedded) {
    PlannedCell w;
    for (int q = 0; q < 8; ++q) w.corners.value[std::size_t(q)] = values[std::size_t(q)];
    w.corners.isovalue = 0.0;
    w.values = relative_values(w.corners);
    classify_cell(w.corners, w.topo);
    w.plan = plan_cell_vertices(w.topo, embedded);
    return w;
}

// Quantized cells: corners in {−2, …, 2}, so many sit exactly at iso 0.
CellValues tie_cell(std::mt19937_64& rng) {
    std::uniform_int_distribution<int> level(-2, 2);
    CellValues t{};
    for (double& x : t) x = double(level(rng));
    return t;
}

struct Checked {
    std::size_t vertices = 0, tie_vertices = 0, cells = 0;
};

// The properties every placement must have; returns what it saw.
void expect_placement_properties(const CellValues& values, bool embedded,
                                 PlacementMode mode, Checked& seen) {
    const PlannedCell w = planned(values, embedded);
    if (w.plan.vertex_count == 0) return;
    const PlaceCellVerticesParams params{.placement = mode,
                                         .embedded = embedded,
                                         .tie_depth = 1e-6};
    CellVertexPositions out;
    PlaceCellVerticesStats st;
    place_cell_vertices(w, params, out, st);
    ++seen.cells;
    const double scale = scale_of(w.values);
    std::size_t shallow = 0;
    for (int v = 0; v < w.plan.vertex_count; ++v) {
        const Eigen::Vector3d& p = out.pos[std::size_t(v)];
        SCOPED_TRACE(::testing::Message() << "vertex " << v << " at " << p.transpose());
        ++seen.vertices;
        EXPECT_GT(depth_in_cell(p), 0.0);
        shallow += depth_in_cell(p) < params.tie_depth;
        if (st.attachment_fallbacks == 0) {
            const double f = std::abs(field(w.values, p));
            if (out.is_tie[std::size_t(v)]) {
                ++seen.tie_vertices;
                EXPECT_LE(f, 1e-3 * scale * (1 + 1e-9));
            } else {
                EXPECT_LE(f, 1e-10 * scale);
            }
        }
        for (int u = 0; u < v; ++u)
            EXPECT_GE((out.pos[std::size_t(u)] - p).norm(), kMinSeparation);
    }
    if (embedded) {
        EXPECT_LE(shallow, st.shallow_tie_vertices);
    }
    EXPECT_LE(st.tie_vertices, std::size_t(w.plan.vertex_count));
}

TEST(PlaceCellVertices, RandomCellsExactlyOnTheSurfaceStrictlyInsideAndApart) {
    std::mt19937_64 rng(20);
    Checked seen;
    for (long long i = 0; i < 4 * 256 * 4; ++i) {
        const CellValues t = isoray::testing::random_cell(rng, i);
        SCOPED_TRACE(i);
        for (bool embedded : {false, true})
            expect_placement_properties(t, embedded,
                                        i % 2 ? PlacementMode::Diagonal
                                              : PlacementMode::Projected,
                                        seen);
        if (HasFailure()) return;
    }
    // Every sign case but the two empty ones has a vertex.
    EXPECT_GE(seen.cells, 2u * 4 * 254 * 4);
    EXPECT_GT(seen.vertices, seen.cells);
}

TEST(PlaceCellVertices, TieCellsStrictlyInsideOnTheSurfaceOrItsPerturbation) {
    std::mt19937_64 rng(21);
    Checked seen;
    for (int i = 0; i < 20000; ++i) {
        const CellValues t = tie_cell(rng);
        SCOPED_TRACE(::testing::Message() << "cell " << i << ": " << t[0] << ' ' << t[1]
                                        << ' ' << t[2] << ' ' << t[3] << ' ' << t[4]
                                        << ' ' << t[5] << ' ' << t[6] << ' ' << t[7]);
        for (bool embedded : {false, true})
            expect_placement_properties(t, embedded, PlacementMode::Projected, seen);
        if (HasFailure()) return;
    }
    // The ladder ran: quantized cells put thousands of vertices on the
    // perturbed surface.
    EXPECT_GT(seen.tie_vertices, 1000u);
}

TEST(PlaceCellVertices, AReusedOutputGivesWhatAFreshOneDoes) {
    std::mt19937_64 rng(22);
    CellVertexPositions reused;
    for (long long i = 0; i < 3000; ++i) {
        const CellValues t = i % 3 == 0 ? tie_cell(rng) : isoray::testing::random_cell(rng, i);
        const bool embedded = i % 2 == 0;
        const PlannedCell w = planned(t, embedded);
        const PlaceCellVerticesParams params{.embedded = embedded, .tie_depth = 1e-6};
        CellVertexPositions fresh;
        PlaceCellVerticesStats a, b;
        place_cell_vertices(w, params, fresh, a);
        place_cell_vertices(w, params, reused, b);
        for (int v = 0; v < w.plan.vertex_count; ++v) {
            ASSERT_EQ(fresh.pos[std::size_t(v)], reused.pos[std::size_t(v)]) << i;
            ASSERT_EQ(fresh.is_tie[std::size_t(v)], reused.is_tie[std::size_t(v)]) << i;
        }
        ASSERT_EQ(a.tie_vertices, b.tie_vertices);
        ASSERT_EQ(a.attachment_fallbacks, b.attachment_fallbacks);
    }
}

// Smallest cos(normal, −∇f) over a component's inner triangles (1 ideal,
// below 0 folded), with the gradient by finite differences of the formula.
double worst_agreement(const PlannedCell& w,
                       const std::array<Eigen::Vector3d, kMaxCellVertices>& pos) {
    double worst = 1.0;
    for (int t = 0; t < w.plan.triangle_count; ++t) {
        const auto& tri = w.plan.triangles[std::size_t(t)];
        const Eigen::Vector3d& a = pos[std::size_t(tri[0])];
        const Eigen::Vector3d& b = pos[std::size_t(tri[1])];
        const Eigen::Vector3d& c = pos[std::size_t(tri[2])];
        const Eigen::Vector3d n = (b - a).cross(c - a);
        const Eigen::Vector3d g = -gradient(w.values, (a + b + c) / 3.0);
        const double d = n.norm() * g.norm();
        worst = std::min(worst, d > 0 ? n.dot(g) / d : -1.0);
    }
    return worst;
}

TEST(PlaceCellVertices, UnfoldingNeverWorsensTheInnerFacesAndKeepsThemExact) {
    std::mt19937_64 rng(23);
    int improved = 0, split = 0;
    for (long long i = 0; i < 4 * 256 * 8; ++i) {
        const CellValues t = isoray::testing::random_cell(rng, i);
        PlannedCell w = planned(t, false);
        if (w.plan.split_components == 0) continue;
        ++split;
        CellVertexPositions out;
        PlaceCellVerticesStats st;
        place_cell_vertices(w, {.embedded = false}, out, st);
        build_inner_faces(w.topo, out.pos, w.plan);
        const double before = worst_agreement(w, out.pos);
        auto pos = out.pos;
        unfold_inner_faces(w, pos);
        const double after = worst_agreement(w, pos);
        SCOPED_TRACE(i);
        // The agreement is recomputed here with a finite-difference
        // gradient: allow its rounding (1e-6 of a cosine).
        EXPECT_GE(after, before - 1e-6);
        improved += after > before + 1e-6;
        for (int v = 0; v < w.plan.vertex_count; ++v) {
            EXPECT_GT(depth_in_cell(pos[std::size_t(v)]), 0.0);
            if (st.attachment_fallbacks == 0 && !out.is_tie[std::size_t(v)]) {
                EXPECT_LE(std::abs(field(w.values, pos[std::size_t(v)])),
                          1e-10 * scale_of(w.values));
            }
        }
        if (HasFailure()) return;
    }
    EXPECT_GT(split, 100);
    EXPECT_GT(improved, 0);  // the pass has something to do on random cells
}

}  // namespace
}  // namespace isoray::detail
