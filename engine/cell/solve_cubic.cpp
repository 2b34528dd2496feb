#include "engine/cell/solve_cubic.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace isoray {

double evaluate(const Cubic& c, double t) {
    const double s = 1.0 - t;
    return ((c.s[0] * s + c.s[1] * t) * s + c.s[2] * t * t) * s +
           c.s[3] * t * t * t;
}

double derivative(const Cubic& c, double t) {
    const double s = 1.0 - t;
    return (c.s[1] - 3.0 * c.s[0]) * s * s + 2.0 * (c.s[2] - c.s[1]) * s * t +
           (3.0 * c.s[3] - c.s[2]) * t * t;
}

CubicPowerForm to_power_form(const Cubic& c) {
    const auto& s = c.s;
    return {{s[0], s[1] - 3.0 * s[0], s[2] - 2.0 * s[1] + 3.0 * s[0],
             s[3] - s[2] + s[1] - s[0]}};
}

Cubic from_power_form(const CubicPowerForm& p) {
    const auto& g = p.g;
    return {{g[0], g[1] + 3.0 * g[0], g[2] + 2.0 * g[1] + 3.0 * g[0],
             g[0] + g[1] + g[2] + g[3]}};
}

Cubic diagonal_cubic(const CellValues& t, int start) {
    Cubic c;
    for (int k = 0; k < 8; ++k) {
        int distance = 0;
        for (int axis = 0; axis < 3; ++axis)
            distance += cube::kCornerOffset[k][axis] !=
                        cube::kCornerOffset[start][axis];
        c.s[distance] += t[k];
    }
    return c;
}

Cubic segment_cubic(const TrilinearMonomials& m, const Eigen::Vector3d& a,
                    const Eigen::Vector3d& b) {
    // Each coordinate is linear in t, x(t) = a + t·d; their products are
    // multiplied out term by term (the zero terms of a general polynomial
    // product are left out: same sums in the same order, a third of the
    // multiplications).
    const double u0 = a.x(), u1 = b.x() - a.x();
    const double v0 = a.y(), v1 = b.y() - a.y();
    const double w0 = a.z(), w1 = b.z() - a.z();
    const std::array<double, 3> uv = {u0 * v0, u0 * v1 + u1 * v0, u1 * v1};
    const std::array<double, 3> vw = {v0 * w0, v0 * w1 + v1 * w0, v1 * w1};
    const std::array<double, 3> uw = {u0 * w0, u0 * w1 + u1 * w0, u1 * w1};
    const std::array<double, 4> uvw = {uv[0] * w0, uv[0] * w1 + uv[1] * w0,
                                       uv[1] * w1 + uv[2] * w0, uv[2] * w1};
    const auto& k = m.a;
    CubicPowerForm p;
    p.g[0] = k[1] * u0 + k[2] * v0 + k[3] * w0 + k[4] * uv[0] + k[5] * vw[0] +
             k[6] * uw[0] + k[7] * uvw[0] + k[0];
    p.g[1] = k[1] * u1 + k[2] * v1 + k[3] * w1 + k[4] * uv[1] + k[5] * vw[1] +
             k[6] * uw[1] + k[7] * uvw[1];
    p.g[2] = k[4] * uv[2] + k[5] * vw[2] + k[6] * uw[2] + k[7] * uvw[2];
    p.g[3] = k[7] * uvw[3];
    return from_power_form(p);
}

namespace {

bool is_positive(double value) { return value >= 0.0; }

// Real roots of q2 t² + q1 t + q0 in the numerically stable form, ascending.
int quadratic_roots(double q2, double q1, double q0, double* r) {
    if (q2 == 0.0) {
        if (q1 == 0.0) return 0;
        r[0] = -q0 / q1;
        return 1;
    }
    const double disc = q1 * q1 - 4.0 * q2 * q0;
    if (disc < 0.0) return 0;
    const double q = -0.5 * (q1 + std::copysign(std::sqrt(disc), q1));
    if (q == 0.0) {
        r[0] = 0.0;
        return 1;
    }
    r[0] = q / q2;
    r[1] = q0 / q;
    if (r[0] > r[1]) std::swap(r[0], r[1]);
    return 2;
}

// The sign change of p inside [a, b], where p is monotone and the perturbed
// sign differs at the two ends (`positive_at_a`). Safeguarded Newton
// (rtsafe-like): the bracket shrinks every step, bisection takes over
// whenever Newton would leave it or its step fails to halve, so flat or
// rounding-noisy pieces still terminate. It stops once the Newton step
// |p/p'| is below kConverged (relative): x is then within a few ulps of the
// root (grinding the bracket down to one ulp by bisection, as the first
// version did, cost ~25 more evaluations per root for nothing). Returns the
// evaluated point of smallest |p|. fa, fb: evaluate(c, a) and
// evaluate(c, b), which the caller has computed already.
// Relative Newton step below which x has converged: 16 ulps.
constexpr double kConverged = 16 * std::numeric_limits<double>::epsilon();

double refine(const Cubic& c, double a, double b, double fa, double fb,
              bool positive_at_a) {
    double best = a, best_abs = std::abs(fa);
    if (std::abs(fb) < best_abs) best = b, best_abs = std::abs(fb);
    // Start at the secant root of the bracket (the midpoint if rounding
    // puts it outside): on a monotone piece it is much closer to the root,
    // one Newton step fewer per root on average (gyroid 96³: 4.3 → 3.2
    // evaluations per root).
    double x = 0.5 * (a + b);
    if (fa != fb) {
        const double secant = a + fa / (fa - fb) * (b - a);
        if (secant > a && secant < b) x = secant;
    }
    double previous_step = b - a;
    for (int iter = 0; iter < 256; ++iter) {
        const double fx = evaluate(c, x);
        if (std::abs(fx) < best_abs) best = x, best_abs = std::abs(fx);
        if (fx == 0.0) break;
        if (is_positive(fx) == positive_at_a)
            a = x;
        else
            b = x;
        const double width = b - a;
        const double mid = a + 0.5 * width;
        if (!(mid > a && mid < b)) break;  // no double left strictly inside
        const double df = derivative(c, x);
        if (df != 0.0 && std::abs(fx / df) <= kConverged * std::abs(x))
            break;  // Newton would move x by a few ulps: x is the root
        double next = df != 0.0 ? x - fx / df : mid;
        if (!(next > a && next < b) ||
            std::abs(next - x) > 0.5 * previous_step)
            next = mid;
        previous_step = std::abs(next - x);
        if (next == x) break;
        x = next;
    }
    return best;
}

CubicRoots solve_isolation(const Cubic& c, const SolveCubicParams& params) {
    const double lo = params.lo, hi = params.hi;
    // Convex hull of the Bernstein form: on [0, 1] p is a sum of S0..S3
    // times nonnegative weights, so when they share a sign p keeps it there,
    // in floating point too (a sum of products of one sign, at the knots
    // below as everywhere). No sign change: no root, without the turning
    // points and the knot evaluations. Most shrunk-edge segments of
    // move_inside miss the surface (gyroid 96³: 122 k of 297 k solves).
    // Caller-given end values decide the end signs themselves: not taken.
    if (!params.value_at_lo && !params.value_at_hi && lo >= 0.0 && hi <= 1.0) {
        const auto& s = c.s;
        if ((s[0] >= 0.0 && s[1] >= 0.0 && s[2] >= 0.0 && s[3] >= 0.0) ||
            (s[0] < 0.0 && s[1] < 0.0 && s[2] < 0.0 && s[3] < 0.0))
            return {};
    }
    const CubicPowerForm pf = to_power_form(c);
    // Turning points: p'(t) = 3 g3 t² + 2 g2 t + g1.
    double turning[2];
    const int n_turning =
        quadratic_roots(3.0 * pf.g[3], 2.0 * pf.g[2], pf.g[1], turning);
    std::array<double, 4> knot{};
    std::array<double, 4> value{};
    int n = 0;
    knot[n] = lo;
    value[n++] = params.value_at_lo ? *params.value_at_lo : evaluate(c, lo);
    for (int i = 0; i < n_turning; ++i)
        if (turning[i] > lo && turning[i] < hi) {
            knot[n] = turning[i];
            value[n++] = evaluate(c, turning[i]);
        }
    knot[n] = hi;
    value[n++] = params.value_at_hi ? *params.value_at_hi : evaluate(c, hi);

    // refine reads the polynomial's own values at the knots: a caller-given
    // end value decides the end's sign but may differ from it.
    const auto poly = [&](int i) {
        if (i == 0 && params.value_at_lo) return evaluate(c, lo);
        if (i == n - 1 && params.value_at_hi) return evaluate(c, hi);
        return value[std::size_t(i)];
    };
    CubicRoots roots;
    for (int i = 0; i + 1 < n; ++i) {
        const bool pa = is_positive(value[i]), pb = is_positive(value[i + 1]);
        if (pa == pb) continue;
        roots.t[roots.count++] =
            refine(c, knot[i], knot[i + 1], poly(i), poly(i + 1), pa);
    }
    return roots;
}

double polish(const CubicPowerForm& p, double x) {
    for (int i = 0; i < 2; ++i) {
        const double f = ((p.g[3] * x + p.g[2]) * x + p.g[1]) * x + p.g[0];
        const double df = (3.0 * p.g[3] * x + 2.0 * p.g[2]) * x + p.g[1];
        if (df == 0.0) break;
        x -= f / df;
    }
    return x;
}

CubicRoots solve_nickalls(const Cubic& c, const SolveCubicParams& params) {
    const CubicPowerForm p = to_power_form(c);
    const double g0 = p.g[0], g1 = p.g[1], g2 = p.g[2], g3 = p.g[3];
    double r[3];
    int n = 0;
    if (g3 != 0.0) {
        const double xn = -g2 / (3.0 * g3);
        const double yn = ((g3 * xn + g2) * xn + g1) * xn + g0;
        const double delta2 = (g2 * g2 - 3.0 * g3 * g1) / (9.0 * g3 * g3);
        const double h2 = 4.0 * g3 * g3 * delta2 * delta2 * delta2;
        const double d3 = yn * yn - h2;
        if (d3 > 0.0) {
            const double sq = std::sqrt(d3);
            r[n++] = xn + std::cbrt((-yn + sq) / (2.0 * g3)) +
                     std::cbrt((-yn - sq) / (2.0 * g3));
        } else if (d3 == 0.0) {
            if (delta2 == 0.0) {
                r[n++] = xn;
            } else {
                const double delta = std::cbrt(yn / (2.0 * g3));
                r[n++] = xn + delta;
                r[n++] = xn + delta;
                r[n++] = xn - 2.0 * delta;
            }
        } else {
            const double delta = std::sqrt(delta2);
            const double h = 2.0 * g3 * delta2 * delta;
            const double theta =
                std::acos(std::clamp(-yn / h, -1.0, 1.0)) / 3.0;
            constexpr double third = 2.0 * std::numbers::pi / 3.0;
            r[n++] = xn + 2.0 * delta * std::cos(theta);
            r[n++] = xn + 2.0 * delta * std::cos(theta + third);
            r[n++] = xn + 2.0 * delta * std::cos(theta - third);
        }
    } else if (g2 != 0.0) {
        const double d2 = g1 * g1 - 4.0 * g2 * g0;
        if (d2 >= 0.0) {
            const double q = -0.5 * (g1 + std::copysign(std::sqrt(d2), g1));
            if (q != 0.0) {
                r[n++] = q / g2;
                r[n++] = g0 / q;
            } else {
                r[n++] = 0.0;
                r[n++] = 0.0;
            }
        }
    } else if (g1 != 0.0) {
        r[n++] = -g0 / g1;
    }
    CubicRoots roots;
    // Polish can push a root that sits on an end by an ulp; accept that slack.
    const double slack = 1e-12;
    for (int i = 0; i < n; ++i) {
        double x = polish(p, r[i]);
        if (x < params.lo - slack || x > params.hi + slack) continue;
        roots.t[roots.count++] = std::clamp(x, params.lo, params.hi);
    }
    for (int i = 1; i < roots.count; ++i)
        for (int j = i; j > 0 && roots.t[j - 1] > roots.t[j]; --j)
            std::swap(roots.t[j - 1], roots.t[j]);
    return roots;
}

}  // namespace

CubicRoots solve_cubic(const Cubic& c, const SolveCubicParams& params) {
    return params.method == CubicMethod::Nickalls ? solve_nickalls(c, params)
                                                  : solve_isolation(c, params);
}

}  // namespace isoray
