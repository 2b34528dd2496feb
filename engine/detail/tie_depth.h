#pragma once
//! \file
//! \brief How far a vertex placed for a tie (a sample equal to the
//! isovalue) is kept from the sample, cell edge or face it would land on, so
//! that float32 rounding of the written coordinates cannot merge it with a
//! neighbour's. Used by the dual mesher (depth inside the cell) and Marching
//! Cubes (fraction of the edge); see docs/ties.md.

#include <Eigen/Core>
#include <algorithm>

#include "engine/volume/volume.h"

namespace isoray::detail {

//! p as a float32 file holds it (each coordinate rounded to nearest).
//! (Each through a volatile float: GCC 12 at -O3 vectorised the three
//! conversions of an inlined call into none, leaving p as it was.)
inline Eigen::Vector3d rounded_to_float32(const Eigen::Vector3d& p) {
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
        const volatile float f = static_cast<float>(p[i]);
        out[i] = static_cast<double>(f);
    }
    return out;
}

//! Float32 steps (units in the last place) of the largest world coordinate.
inline constexpr double kTieFloatSteps = 64;

//! kTieFloatSteps float32 steps at the largest |world coordinate| of the
//! index box [lo, hi] (sample indices, padding included), in units of the
//! finest spacing (cell units), at most 0.02 cells.
inline double float32_tie_depth(const VolumeView& v, const Eigen::Vector3d& lo,
                                const Eigen::Vector3d& hi) {
    const double largest = std::max(v.to_world(lo).cwiseAbs().maxCoeff(),
                                    v.to_world(hi).cwiseAbs().maxCoeff());
    const double h = v.geometry.spacing_world.cwiseAbs().minCoeff();
    return std::min(0.02, kTieFloatSteps * 0x1p-24 * std::max(largest, h) / h);
}

}  // namespace isoray::detail
