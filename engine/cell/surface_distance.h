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
#include <vector>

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

// The cell of [cell_lo, cell_hi) holding x, or the nearest one, with its
// values relative to iso, read again only when the cell changes (Newton's
// steps mostly stay in one cell). A grid with `corners(i, j, k, out)`
// (detail::PaddedSampler) reads a cell in one call.
template <class Grid>
class CellCursor {
public:
    CellCursor(const Grid& grid, const std::array<long, 3>& cell_lo,
               const std::array<long, 3>& cell_hi, double isovalue)
        : grid_(grid), lo_(cell_lo), hi_(cell_hi), iso_(isovalue) {}

    // The cell's low corner (grid units).
    const std::array<long, 3>& at(const Eigen::Vector3d& x) {
        std::array<long, 3> c{};
        for (std::size_t a = 0; a < 3; ++a)
            c[a] = std::clamp(long(std::floor(x[long(a)])), lo_[a], hi_[a] - 1);
        if (!valid_ || c != cell_) {
            CellCorners corners;
            corners.isovalue = iso_;
            if constexpr (requires { grid_.corners(0L, 0L, 0L, corners.value); }) {
                grid_.corners(c[0], c[1], c[2], corners.value);
            } else {
                for (int k = 0; k < 8; ++k) {
                    const auto& o = cube::kCornerOffset[std::size_t(k)];
                    corners.value[std::size_t(k)] = grid_(c[0] + o[0], c[1] + o[1], c[2] + o[2]);
                }
            }
            values_ = relative_values(corners);
            monomials_ = trilinear_monomials(values_);
            cell_ = c;
            valid_ = true;
        }
        return cell_;
    }
    const CellValues& values() const { return values_; }
    const TrilinearMonomials& monomials() const { return monomials_; }

private:
    const Grid& grid_;
    std::array<long, 3> lo_, hi_;
    double iso_;
    bool valid_ = false;
    std::array<long, 3> cell_{};
    CellValues values_{};
    TrilinearMonomials monomials_{};
};

}  // namespace detail

template <class Grid>
double surface_distance_bound(const Grid& grid, const std::array<long, 3>& cell_lo,
                              const std::array<long, 3>& cell_hi, double isovalue,
                              const Eigen::Vector3d& x0, double reach) {
    constexpr int kSteps = 12;
    constexpr double kConverged = 1e-6;  // voxels: the last step's length
    Eigen::Vector3d x = x0;
    detail::CellCursor<Grid> cursor(grid, cell_lo, cell_hi, isovalue);
    for (int it = 0; it < kSteps; ++it) {
        const auto& c = cursor.at(x);
        const CellValues& t = cursor.values();
        const Eigen::Vector3d u = x - Eigen::Vector3d(double(c[0]), double(c[1]), double(c[2]));
        const Eigen::Vector3d g = trilinear_gradient(cursor.monomials(), u);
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
    detail::CellCursor<Grid> cursor(grid, cell_lo, cell_hi, isovalue);
    for (int it = 0; it < kSteps; ++it) {
        const auto& c = cursor.at(x);
        const CellValues& t = cursor.values();
        const Eigen::Vector3d origin{double(c[0]), double(c[1]), double(c[2])};
        const Eigen::Vector3d u = x - origin;
        if ((u.array() < 0.0).any() || (u.array() > 1.0).any())
            return std::nullopt;  // outside the cells
        const TrilinearMonomials& m = cursor.monomials();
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

//! Initial samples of triangle_near_surface at most this far apart
//! (voxels).
inline constexpr double kFaceSampleSpacing = 1.0;

namespace detail {

// The largest distance from a point of triangle (a, b, c) to its nearest
// corner: the circumradius when the triangle is acute, else at most half
// its longest side (the point lies on that side).
inline double covering_radius(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                              const Eigen::Vector3d& c) {
    const double ab = (b - a).squaredNorm(), bc = (c - b).squaredNorm(),
                 ca = (a - c).squaredNorm();
    const double longest = std::max({ab, bc, ca});
    if (2 * longest >= ab + bc + ca) return 0.5 * std::sqrt(longest);  // right or obtuse
    const double twice_area = (b - a).cross(c - a).norm();
    return std::sqrt(ab * bc * ca) / (2 * twice_area);
}

}  // namespace detail

//! Whether every point of triangle (a, b, c) (grid units) lies within
//! `tolerance` (voxels) of the trilinear surface f = iso, decided from
//! upper bounds only, so a yes is certain up to the bound's own 1e-6: the
//! distance is 1-Lipschitz, so a piece of the triangle whose corners are
//! within b_max of the surface is within b_max + r of it everywhere, r the
//! piece's covering_radius. Samples (surface_distance_bound; the corners
//! are surface points, at 0) start on a lattice kFaceSampleSpacing apart at
//! most; a piece that is neither certain nor refuted by a sample beyond the
//! tolerance is split in four, down to 1/32 of the lattice, where it
//! counts as too far. Newton's steps give up 4 tolerances away.
template <class Grid>
bool triangle_near_surface(const Grid& grid, const std::array<long, 3>& cell_lo,
                           const std::array<long, 3>& cell_hi, double isovalue,
                           const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c, double tolerance) {
    constexpr double kReach = 4.0;  // tolerances
    constexpr int kMaxDepth = 5;    // halvings of the lattice
    const auto bound = [&](const Eigen::Vector3d& x) {
        return surface_distance_bound(grid, cell_lo, cell_hi, isovalue, x, kReach * tolerance);
    };
    const Eigen::Vector3d ab = b - a, ac = c - a;
    const double longest = std::max({ab.norm(), ac.norm(), (ac - ab).norm()});
    const int n = std::max(1, int(std::ceil(longest / kFaceSampleSpacing)));
    // Lattice bounds, row i (along ab) holding n − i + 1 points along ac.
    std::vector<double> lattice;
    lattice.reserve(std::size_t((n + 1) * (n + 2) / 2));
    const auto at = [&](int i, int j) { return a + ab * (double(i) / n) + ac * (double(j) / n); };
    for (int i = 0; i <= n; ++i)
        for (int j = 0; i + j <= n; ++j) {
            const bool corner = (i == 0 && j == 0) || i == n || j == n;
            const double d = corner ? 0.0 : bound(at(i, j));
            if (d > tolerance) return false;
            lattice.push_back(d);
        }
    const auto index = [&](int i, int j) {
        return std::size_t(i * (n + 1) - i * (i - 1) / 2 + j);
    };
    // Each lattice piece, split until certain.
    struct Piece {
        std::array<Eigen::Vector3d, 3> p;
        std::array<double, 3> d;
        int depth;
    };
    std::vector<Piece> stack;
    const auto certain = [&](const Piece& q) {
        const double worst = std::max({q.d[0], q.d[1], q.d[2]});
        return worst + detail::covering_radius(q.p[0], q.p[1], q.p[2]) <= tolerance;
    };
    for (int i = 0; i < n; ++i)
        for (int j = 0; i + j < n; ++j) {
            stack.push_back({{at(i, j), at(i + 1, j), at(i, j + 1)},
                             {lattice[index(i, j)], lattice[index(i + 1, j)],
                              lattice[index(i, j + 1)]},
                             0});
            if (i + j + 1 < n)
                stack.push_back({{at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)},
                                 {lattice[index(i + 1, j)], lattice[index(i + 1, j + 1)],
                                  lattice[index(i, j + 1)]},
                                 0});
        }
    while (!stack.empty()) {
        const Piece q = stack.back();
        stack.pop_back();
        if (certain(q)) continue;
        if (q.depth == kMaxDepth) return false;
        std::array<Eigen::Vector3d, 3> m;
        std::array<double, 3> md{};
        for (int k = 0; k < 3; ++k) {
            const auto uk = std::size_t(k), vk = std::size_t((k + 1) % 3);
            m[uk] = 0.5 * (q.p[uk] + q.p[vk]);
            md[uk] = bound(m[uk]);
            if (md[uk] > tolerance) return false;
        }
        // Corners k and the midpoints of the sides from it: m[k] is on side
        // (k, k+1).
        stack.push_back({{q.p[0], m[0], m[2]}, {q.d[0], md[0], md[2]}, q.depth + 1});
        stack.push_back({{m[0], q.p[1], m[1]}, {md[0], q.d[1], md[1]}, q.depth + 1});
        stack.push_back({{m[2], m[1], q.p[2]}, {md[2], md[1], q.d[2]}, q.depth + 1});
        stack.push_back({{m[0], m[1], m[2]}, {md[0], md[1], md[2]}, q.depth + 1});
    }
    return true;
}

}  // namespace isoray
