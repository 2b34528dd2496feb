#pragma once
// Small test-side helpers on volumes: independent trilinear evaluation and
// virtual padding, written without engine code so they can judge it.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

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

//! The surface point f = iso of v's trilinear interpolant that damped Newton
//! steps along the gradient reach from index-space point q0 (index units),
//! or false if they reach none in 64 steps.
inline bool newton_project(const VolumeView& v, double iso, Eigen::Vector3d q0,
                           Eigen::Vector3d& out) {
    const Eigen::Vector3d s = v.geometry.spacing_world, o = v.geometry.origin_world;
    const auto eval = [&](const Eigen::Vector3d& q, Eigen::Vector3d& g) {
        return trilinear_value_and_gradient(v, o + q.cwiseProduct(s), g) - iso;
    };
    Eigen::Vector3d q = q0, g;
    double f = eval(q, g);
    for (int it = 0; it < 64; ++it) {
        const double g2 = g.squaredNorm();
        if (std::abs(f) <= 1e-12 * (1 + std::abs(iso)) ||
            (g2 > 0 && std::abs(f) / std::sqrt(g2) < 1e-10)) {
            out = q;
            return true;
        }
        if (!(g2 > 0)) return false;
        const Eigen::Vector3d step = (f / g2) * g;
        // Halve the step until |f − iso| falls.
        double lambda = 1;
        Eigen::Vector3d next, gn;
        double fn = 0;
        for (int h = 0; h < 30; ++h, lambda *= 0.5) {
            next = q - lambda * step;
            fn = eval(next, gn);
            if (std::abs(fn) < std::abs(f)) break;
        }
        if (!(std::abs(fn) < std::abs(f))) return false;
        q = next;
        f = fn;
        g = gn;
    }
    return false;
}

//! Up to 8 foot-point steps from surface point `nearest` (index units) of
//! index-space point p: p moved onto the tangent plane at `nearest`, then
//! newton_project; `offer` takes every surface point found and updates
//! `best` and `nearest`, and the steps stop when one gains nothing.
template <class Offer>
void foot_point_steps(const VolumeView& v, double iso, const Eigen::Vector3d& p,
                      const Eigen::Vector3d& nearest, const double& best, const Offer& offer) {
    const Eigen::Vector3d s = v.geometry.spacing_world, o = v.geometry.origin_world;
    Eigen::Vector3d q;
    for (int it = 0; it < 8 && best < 1e300; ++it) {
        Eigen::Vector3d g;
        trilinear_value_and_gradient(v, o + nearest.cwiseProduct(s), g);
        if (!(g.norm() > 0)) break;
        const Eigen::Vector3d n = g.normalized();
        const Eigen::Vector3d foot = p - (p - nearest).dot(n) * n;
        const double before = best;
        if (newton_project(v, iso, foot, q)) offer(q);
        if (!(best < before - 1e-9)) break;
    }
}

//! An upper bound on the distance (voxels, index space) from world point p to
//! the trilinear surface f = iso of v: the nearest of the surface points
//! found (any surface point bounds the distance to the nearest one). Found:
//! newton_project from p; when that is more than `good_enough` away or
//! fails, also the nearest sign change of f − iso along the three axes and
//! the gradient through p, both ways, within 4 voxels (steps of 1/32 voxel,
//! then bisection); then, from the nearest so far, up to 8 foot-point steps
//! (p moved onto the tangent plane there, newton_project again). +∞ if no
//! surface point is found.
inline double newton_distance_to_surface(const VolumeView& v, double iso,
                                         const Eigen::Vector3d& p_world,
                                         double good_enough = 0) {
    const Eigen::Vector3d s = v.geometry.spacing_world, o = v.geometry.origin_world;
    const Eigen::Vector3d p = (p_world - o).cwiseQuotient(s);  // index units
    const auto value = [&](const Eigen::Vector3d& q) {
        return trilinear_value(v, o + q.cwiseProduct(s)) - iso;
    };
    double best = 1e300;
    Eigen::Vector3d nearest = p;
    const auto offer = [&](const Eigen::Vector3d& q) {
        if ((q - p).norm() < best) {
            best = (q - p).norm();
            nearest = q;
        }
    };
    Eigen::Vector3d q;
    if (newton_project(v, iso, p, q)) offer(q);
    if (best <= good_enough) return best;
    const double f0 = value(p);
    if (f0 == 0) return 0;
    Eigen::Vector3d g0;
    trilinear_value_and_gradient(v, p_world, g0);
    std::vector<Eigen::Vector3d> dirs = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                         Eigen::Vector3d::UnitZ()};
    if (g0.norm() > 0) dirs.push_back(g0.normalized());
    for (const Eigen::Vector3d& d0 : dirs)
        for (double sign : {1.0, -1.0}) {
            const Eigen::Vector3d d = sign * d0;
            double t0 = 0, v0 = f0;
            for (int i = 1; i <= 128 && t0 < best; ++i) {
                const double t1 = i / 32.0;
                const double v1 = value(p + t1 * d);
                if ((v0 < 0) != (v1 < 0) || v1 == 0) {
                    double lo = t0, hi = t1;
                    for (int h = 0; h < 40; ++h) {
                        const double m = 0.5 * (lo + hi);
                        if ((value(p + m * d) < 0) == (v0 < 0)) lo = m; else hi = m;
                    }
                    offer(p + hi * d);
                    break;
                }
                t0 = t1;
                v0 = v1;
            }
        }
    foot_point_steps(v, iso, p, nearest, best, offer);
    return best;
}

//! A second upper bound on the distance (voxels) from world point p to the
//! trilinear surface f = iso of v, by search rather than descent, for the
//! points newton_distance_to_surface may overestimate: every sample of a
//! grid 1/32 voxel apart within `radius` of p (inside the volume) where f =
//! iso, every sign change along that grid's edges (bisected to 1e-12 of
//! an edge), and every sample, grid edge, cell face and cell of v whose
//! corners all equal iso is on the surface; the nearest is then moved by up to 8
//! foot-point steps (as in newton_distance_to_surface). +∞ if none.
inline double searched_distance_to_surface(const VolumeView& v, double iso,
                                           const Eigen::Vector3d& p_world, double radius) {
    constexpr double kStep = 1.0 / 32;
    const Eigen::Vector3d s = v.geometry.spacing_world, o = v.geometry.origin_world;
    const Eigen::Vector3d p = (p_world - o).cwiseQuotient(s);
    const auto value = [&](const Eigen::Vector3d& q) {
        return trilinear_value(v, o + q.cwiseProduct(s)) - iso;
    };
    const int m = int(std::ceil(radius / kStep));
    const int side = 2 * m + 1;
    std::vector<double> f(std::size_t(side) * side * side);
    std::vector<char> inside(f.size());
    const auto point = [&](int i, int j, int k) {
        return Eigen::Vector3d(p + kStep * Eigen::Vector3d(i - m, j - m, k - m));
    };
    const auto id = [&](int i, int j, int k) {
        return (std::size_t(k) * side + std::size_t(j)) * side + std::size_t(i);
    };
    for (int k = 0; k < side; ++k)
        for (int j = 0; j < side; ++j)
            for (int i = 0; i < side; ++i) {
                const Eigen::Vector3d q = point(i, j, k);
                bool in = true;
                for (int a = 0; a < 3; ++a) in &= q[a] >= 0 && q[a] <= v.dims()[a] - 1;
                inside[id(i, j, k)] = in;
                if (in) f[id(i, j, k)] = value(q);
            }
    double best = 1e300;
    Eigen::Vector3d nearest = p;
    const auto offer = [&](const Eigen::Vector3d& q) {
        if ((q - p).norm() < best) {
            best = (q - p).norm();
            nearest = q;
        }
    };
    for (int k = 0; k < side; ++k)
        for (int j = 0; j < side; ++j)
            for (int i = 0; i < side; ++i) {
                if (!inside[id(i, j, k)]) continue;
                const double fa = f[id(i, j, k)];
                const Eigen::Vector3d a = point(i, j, k);
                if (fa == 0) offer(a);
                const int next[3][3] = {{i + 1, j, k}, {i, j + 1, k}, {i, j, k + 1}};
                for (const auto& n : next) {
                    if (n[0] >= side || n[1] >= side || n[2] >= side ||
                        !inside[id(n[0], n[1], n[2])])
                        continue;
                    const double fb = f[id(n[0], n[1], n[2])];
                    if ((fa < 0) == (fb < 0)) continue;
                    Eigen::Vector3d lo = a, hi = point(n[0], n[1], n[2]);
                    for (int h = 0; h < 40; ++h) {
                        const Eigen::Vector3d mid = 0.5 * (lo + hi);
                        if ((value(mid) < 0) == (fa < 0)) lo = mid; else hi = mid;
                    }
                    offer(hi);
                }
            }
    // On tie fields the surface has pieces no sign change shows: samples
    // equal to iso where it touches iso and nowhere else around.
    Eigen::Vector3i lo, hi;
    for (int a = 0; a < 3; ++a) {
        lo[a] = std::max(0, int(std::ceil(p[a] - radius)));
        hi[a] = std::min(v.dims()[a] - 1, int(std::floor(p[a] + radius)));
    }
    // A grid edge, cell face or cell whose corners all equal iso lies on
    // the surface (f is multilinear on it): its point nearest p.
    const auto at_iso = [&](int i, int j, int k) {
        return i >= 0 && j >= 0 && k >= 0 && i < v.dims().x() && j < v.dims().y() &&
               k < v.dims().z() && v.value(i, j, k) == iso;
    };
    for (int k = lo.z() - 1; k <= hi.z(); ++k)
        for (int j = lo.y() - 1; j <= hi.y(); ++j)
            for (int i = lo.x() - 1; i <= hi.x(); ++i)
                for (int box = 0; box < 8; ++box) {  // extent per axis: 0 or 1
                    const int e[3] = {box & 1, (box >> 1) & 1, (box >> 2) & 1};
                    bool flat = true;
                    for (int c = 0; c < 8 && flat; ++c)
                        flat = at_iso(i + (c & 1) * e[0], j + ((c >> 1) & 1) * e[1],
                                      k + ((c >> 2) & 1) * e[2]);
                    if (!flat) continue;
                    const Eigen::Vector3d corner(i, j, k);
                    Eigen::Vector3d q2 = corner;
                    for (int a = 0; a < 3; ++a)
                        q2[a] = std::clamp(p[a], corner[a], corner[a] + e[a]);
                    offer(q2);
                }
    foot_point_steps(v, iso, p, nearest, best, offer);
    return best;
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
