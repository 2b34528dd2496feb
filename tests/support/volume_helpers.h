#pragma once
// Small test-side helpers on volumes: independent trilinear evaluation and
// virtual padding, written without engine code so they can judge it.

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/volume/volume.h"

namespace isoray::test {

//! A test input: a volume, its name for traces, and the isovalue to mesh.
struct NamedVolume {
    std::string name;
    Volume volume;
    double iso = 0.0;
};

//! The trilinear interpolant of v and its gradient (per voxel index unit) at
//! world point p; points outside use the nearest cell's extension.
inline double trilinear_value_and_gradient(const VolumeView& v,
                                           const Eigen::Vector3d& p_world,
                                           Eigen::Vector3d& gradient) {
    const Eigen::Vector3d q = (p_world - v.geometry.origin_world)
                                  .cwiseQuotient(v.geometry.spacing_world);
    int c[3];
    double u[3];
    for (int a = 0; a < 3; ++a) {
        c[a] = std::clamp(int(std::floor(q[a])), 0, v.dims()[a] - 2);
        u[a] = q[a] - c[a];
    }
    double f = 0;
    gradient.setZero();
    for (int k = 0; k < 8; ++k) {
        const int d[3] = {k & 1, (k >> 1) & 1, (k >> 2) & 1};
        const double val = v.value(c[0] + d[0], c[1] + d[1], c[2] + d[2]);
        double w[3];
        for (int a = 0; a < 3; ++a) w[a] = d[a] ? u[a] : 1 - u[a];
        f += w[0] * w[1] * w[2] * val;
        gradient.x() += (d[0] ? 1 : -1) * w[1] * w[2] * val;
        gradient.y() += (d[1] ? 1 : -1) * w[0] * w[2] * val;
        gradient.z() += (d[2] ? 1 : -1) * w[0] * w[1] * val;
    }
    return f;
}

inline double trilinear_value(const VolumeView& v, const Eigen::Vector3d& p_world) {
    Eigen::Vector3d g;
    return trilinear_value_and_gradient(v, p_world, g);
}

//! |f(p) − iso| / ‖∇f(p)‖ in voxels (spacing-normalised index space), f the
//! trilinear interpolant of v at world point p.
inline double voxel_distance_to_surface(const VolumeView& v, double iso,
                                        const Eigen::Vector3d& p_world) {
    Eigen::Vector3d g;
    const double f = trilinear_value_and_gradient(v, p_world, g);
    const double gn = g.norm();
    if (gn == 0) return f == iso ? 0.0 : 1e300;
    return std::abs(f - iso) / gn;
}

//! v with one layer of `outside` around it (float64), origin moved by one
//! spacing so that world positions are unchanged.
inline Volume padded(const VolumeView& v, double outside) {
    VolumeGeometry g = v.geometry;
    g.dims += Eigen::Vector3i::Constant(2);
    g.origin_world -= g.spacing_world;
    Volume out(g, DType::Float64);
    auto s = out.samples<double>();
    std::fill(s.begin(), s.end(), outside);
    for (int k = 0; k < v.dims().z(); ++k)
        for (int j = 0; j < v.dims().y(); ++j)
            for (int i = 0; i < v.dims().x(); ++i)
                s[out.view().index(i + 1, j + 1, k + 1)] = v.value(i, j, k);
    return out;
}

}  // namespace isoray::test
