#pragma once
//! \file
//! \brief The trilinear field of one cell: corner input, monomial form,
//! evaluation and gradient in cell-local coordinates.
//!
//! Cell-local coordinates (u, v, w) ∈ [0, 1]³ follow engine/cell/cube.h: corner
//! V_k sits at cube::kCornerOffset[k]. All values here are *relative to the
//! isovalue*: T_k = f(V_k) − iso, in field units (Sreevalsan-Nair, Linsen &
//! Hamann, JVRB 2007, Eq. 1).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

#include "engine/cell/cube.h"

namespace isoray {

//! One cell as sampled: the 8 corner values (field units, V0..V7 order of
//! engine/cell/cube.h) and the isovalue.
struct CellCorners {
    std::array<double, 8> value{};
    double isovalue = 0.0;
};

//! Corner values minus the isovalue, T_k = value_k − iso (field units).
using CellValues = std::array<double, 8>;

//! Distance of a cell-local point (cell units, [0, 1]³) to the cell's
//! boundary: 0 on a face, 0.5 at the centre.
inline double depth_in_cell(const Eigen::Vector3d& p) {
    double d = 1.0;
    for (int a = 0; a < 3; ++a) d = std::min({d, p[a], 1.0 - p[a]});
    return d;
}

//! Where f − iso, linear along a grid edge, is zero: the fraction of the
//! edge from the end with relative value t0 to the end with t1 (field units,
//! of opposite signs or one of them 0), in [0, 1]. The one formula for every
//! edge crossing, so that the meshers, the octree index and scoring agree on
//! it bit for bit.
inline double edge_root(double t0, double t1) { return t0 / (t0 - t1); }

//! Smallest |T| kept as it is (field units). A corner closer to iso than
//! this without equalling it (iso = 1e-300 or 5e-324 on integer data) is
//! moved out to it, its sign kept: the face and body tests multiply up to
//! three corner values, which would underflow (a subnormal T times a
//! fraction below one half even rounds to 0, flipping its sign). The
//! surface moves by at most 1e-100 field units at such a corner.
inline constexpr double kMinRelativeValue = 1e-100;

//! T_k = value_k − iso (with kMinRelativeValue's guard). Every per-cell
//! stage derives its signs from this one subtraction, a function of the
//! sample and iso alone, so two cells sharing a face see bit-identical face
//! values.
inline CellValues relative_values(const CellCorners& c) {
    CellValues t{};
    for (int k = 0; k < 8; ++k) {
        const double x = c.value[k] - c.isovalue;
        t[k] = x != 0.0 && std::abs(x) < kMinRelativeValue
                   ? std::copysign(kMinRelativeValue, x)
                   : x;
    }
    return t;
}

//! Monomial form f − iso = a0 + a1u + a2v + a3w + a4uv + a5vw + a6uw + a7uvw
//! (the coefficient names of the body-saddle formulas in classify_cell.h).
struct TrilinearMonomials {
    std::array<double, 8> a{};
};

inline TrilinearMonomials trilinear_monomials(const CellValues& t) {
    TrilinearMonomials m;
    m.a[0] = t[0];
    m.a[1] = t[1] - t[0];
    m.a[2] = t[3] - t[0];
    m.a[3] = t[4] - t[0];
    m.a[4] = t[2] - t[1] - t[3] + t[0];
    m.a[5] = t[7] - t[3] - t[4] + t[0];
    m.a[6] = t[5] - t[1] - t[4] + t[0];
    m.a[7] = t[6] - t[2] - t[5] - t[7] + t[1] + t[3] + t[4] - t[0];
    return m;
}

//! (1 − s)·a + s·b: exact at s = 0 and s = 1, so corner values are
//! reproduced bit for bit.
inline double lerp(double a, double b, double s) {
    return (1.0 - s) * a + s * b;
}

//! f − iso at cell-local p, by nested linear interpolation (exact at the
//! corners and linear along edges, which the sign conventions rely on).
inline double trilinear(const CellValues& t, const Eigen::Vector3d& p) {
    const double u = p.x(), v = p.y(), w = p.z();
    const double e0 = lerp(t[0], t[1], u), e2 = lerp(t[3], t[2], u);
    const double e4 = lerp(t[4], t[5], u), e6 = lerp(t[7], t[6], u);
    return lerp(lerp(e0, e2, v), lerp(e4, e6, v), w);
}

//! ∇f in field units per cell-local unit.
inline Eigen::Vector3d trilinear_gradient(const TrilinearMonomials& m,
                                          const Eigen::Vector3d& p) {
    const auto& a = m.a;
    const double u = p.x(), v = p.y(), w = p.z();
    return {a[1] + a[4] * v + a[6] * w + a[7] * v * w,
            a[2] + a[4] * u + a[5] * w + a[7] * u * w,
            a[3] + a[5] * v + a[6] * u + a[7] * u * v};
}

//! Hessian of f (its diagonal is zero: f is linear in each coordinate).
inline Eigen::Matrix3d trilinear_hessian(const TrilinearMonomials& m,
                                         const Eigen::Vector3d& p) {
    const auto& a = m.a;
    const double huv = a[4] + a[7] * p.z();
    const double hvw = a[5] + a[7] * p.x();
    const double huw = a[6] + a[7] * p.y();
    Eigen::Matrix3d h;
    h << 0.0, huv, huw, huv, 0.0, hvw, huw, hvw, 0.0;
    return h;
}

//! Largest |T_k|: the scale that the exactness bounds are relative to.
inline double value_scale(const CellValues& t) {
    double s = 0.0;
    for (double x : t) s = x < 0 ? (-x > s ? -x : s) : (x > s ? x : s);
    return s;
}

//! Cell-local position of corner k.
inline Eigen::Vector3d corner_position(int k) {
    return {double(cube::kCornerOffset[k][0]), double(cube::kCornerOffset[k][1]),
            double(cube::kCornerOffset[k][2])};
}

}  // namespace isoray
