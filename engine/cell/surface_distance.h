#pragma once
//! \file
//! \brief An upper bound on the distance from a point to the piecewise
//! trilinear isosurface of a grid: the check that a mesh's faces stay near
//! the exact surface (the adaptive mesher's distance test, mesh
//! simplification).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <optional>

#include "engine/cell/cell_field.h"
#include "engine/cell/cube.h"
#include "engine/cell/solve_cubic.h"

namespace isoray {

//! An upper bound on the distance (grid units, voxels) from x0 to the
//! trilinear surface f = iso, or +∞ when none is found within `reach`:
//! the surface point that Newton's steps along the gradient reach from x0
//! (each step −(f − iso) ∇f / |∇f|², in the field of the cell holding the
//! point, or of the nearest one, extended, outside [cell_lo, cell_hi)).
//! Any surface point bounds the distance to the nearest one, so the bound
//! holds however far from the nearest the steps end. `grid(x, y, z)` gives
//! the sample at grid point (x, y, z); cell c spans [c, c + 1] per axis.
namespace detail {

// The cell of [cell_lo, cell_hi) holding x, or the nearest one, and its
// values relative to iso.
template <class Grid>
std::array<long, 3> cell_at(const Grid& grid, const std::array<long, 3>& cell_lo,
                            const std::array<long, 3>& cell_hi, double isovalue,
                            const Eigen::Vector3d& x, CellValues& t) {
    std::array<long, 3> c{};
    for (std::size_t a = 0; a < 3; ++a)
        c[a] = std::clamp(long(std::floor(x[long(a)])), cell_lo[a], cell_hi[a] - 1);
    CellCorners corners;
    corners.isovalue = isovalue;
    for (int k = 0; k < 8; ++k) {
        const auto& o = cube::kCornerOffset[std::size_t(k)];
        corners.value[std::size_t(k)] = grid(c[0] + o[0], c[1] + o[1], c[2] + o[2]);
    }
    t = relative_values(corners);
    return c;
}

}  // namespace detail

template <class Grid>
double surface_distance_bound(const Grid& grid, const std::array<long, 3>& cell_lo,
                              const std::array<long, 3>& cell_hi, double isovalue,
                              const Eigen::Vector3d& x0, double reach) {
    constexpr int kSteps = 12;
    constexpr double kConverged = 1e-6;  // voxels: the last step's length
    Eigen::Vector3d x = x0;
    for (int it = 0; it < kSteps; ++it) {
        CellValues t;
        const auto c = detail::cell_at(grid, cell_lo, cell_hi, isovalue, x, t);
        const Eigen::Vector3d u = x - Eigen::Vector3d(double(c[0]), double(c[1]), double(c[2]));
        const Eigen::Vector3d g = trilinear_gradient(trilinear_monomials(t), u);
        const double g2 = g.squaredNorm();
        if (!(g2 > 0)) break;
        const Eigen::Vector3d step = (trilinear(t, u) / g2) * g;
        x -= step;
        if (!((x - x0).norm() <= reach)) break;
        if (step.norm() <= kConverged) return (x - x0).norm() + kConverged;
    }
    return std::numeric_limits<double>::infinity();
}

//! A point of the trilinear surface f = iso near x0 (grid units), by ray
//! intersection: Newton's steps along the gradient (as in
//! surface_distance_bound) to near the surface, then the exact root (the
//! cell's cubic along the gradient line through that point, clipped to the
//! cell, solve_cubic) nearest it. Nothing when the steps leave `reach` or
//! [cell_lo, cell_hi), or the last line holds no root.
template <class Grid>
std::optional<Eigen::Vector3d> project_to_surface(const Grid& grid,
                                                  const std::array<long, 3>& cell_lo,
                                                  const std::array<long, 3>& cell_hi,
                                                  double isovalue, const Eigen::Vector3d& x0,
                                                  double reach) {
    constexpr int kSteps = 12;
    constexpr double kNear = 1e-3;  // voxels: a step this short ends Newton's walk
    Eigen::Vector3d x = x0;
    for (int it = 0; it < kSteps; ++it) {
        CellValues t;
        const auto c = detail::cell_at(grid, cell_lo, cell_hi, isovalue, x, t);
        const Eigen::Vector3d origin{double(c[0]), double(c[1]), double(c[2])};
        const Eigen::Vector3d u = x - origin;
        if ((u.array() < 0.0).any() || (u.array() > 1.0).any())
            return std::nullopt;  // outside the cells
        const TrilinearMonomials m = trilinear_monomials(t);
        const Eigen::Vector3d g = trilinear_gradient(m, u);
        const double g2 = g.squaredNorm();
        if (!(g2 > 0)) return std::nullopt;
        const Eigen::Vector3d step = (trilinear(t, u) / g2) * g;
        if (step.norm() > kNear) {
            x -= step;
            if (!((x - x0).norm() <= reach)) return std::nullopt;
            continue;
        }
        // The gradient line through x, clipped to the cell [0, 1]³.
        const Eigen::Vector3d d = g / std::sqrt(g2);
        double lo = -2.0, hi = 2.0;  // cell units along d; the cell's diagonal is √3
        for (int a = 0; a < 3; ++a) {
            if (d[a] == 0) continue;
            double t0 = -u[a] / d[a], t1 = (1 - u[a]) / d[a];
            if (t0 > t1) std::swap(t0, t1);
            lo = std::max(lo, t0);
            hi = std::min(hi, t1);
        }
        if (!(hi > lo)) return std::nullopt;
        const Eigen::Vector3d a = u + lo * d, b = u + hi * d;
        const CubicRoots roots = solve_cubic(segment_cubic(m, a, b));
        std::optional<Eigen::Vector3d> best;
        double best_d2 = std::numeric_limits<double>::infinity();
        for (int r = 0; r < roots.count; ++r) {
            const Eigen::Vector3d p = origin + a + roots.t[std::size_t(r)] * (b - a);
            const double d2 = (p - x).squaredNorm();
            if (d2 < best_d2) best_d2 = d2, best = p;
        }
        return best;
    }
    return std::nullopt;
}

//! Samples of triangle_near_surface at most this far apart (voxels), with
//! a multiple of 4 intervals per side so that every side's midpoint and
//! quarter points are among them: the distance varies smoothly over a
//! face, so what lies between samples exceeds them by a small fraction of
//! a voxel.
inline constexpr double kFaceSampleSpacing = 1.0;

//! Whether every sample of triangle (a, b, c) — a barycentric lattice
//! kFaceSampleSpacing apart at most, corners left out (they are surface
//! points already) — has a surface_distance_bound of at most `tolerance`
//! (voxels; Newton's steps give up 4 tolerances away).
template <class Grid>
bool triangle_near_surface(const Grid& grid, const std::array<long, 3>& cell_lo,
                           const std::array<long, 3>& cell_hi, double isovalue,
                           const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c, double tolerance) {
    constexpr double kReach = 4.0;  // tolerances
    const Eigen::Vector3d ab = b - a, ac = c - a;
    const double longest = std::max({ab.norm(), ac.norm(), (ac - ab).norm()});
    const int n = 4 * std::max(1, int(std::ceil(longest / (4 * kFaceSampleSpacing))));
    for (int i = 0; i <= n; ++i)
        for (int j = 0; i + j <= n; ++j) {
            if ((i == 0 && j == 0) || i == n || j == n) continue;  // corners
            const Eigen::Vector3d x = a + ab * (double(i) / n) + ac * (double(j) / n);
            if (surface_distance_bound(grid, cell_lo, cell_hi, isovalue, x,
                                       kReach * tolerance) > tolerance)
                return false;
        }
    return true;
}

}  // namespace isoray
