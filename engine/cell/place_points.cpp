#include "engine/cell/place_points.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <optional>
#include <span>

#include "engine/detail/cone_score.h"
#include "engine/detail/deferred.h"

namespace isoray {
namespace {

constexpr std::array<int, 4> kDiagonalEnd = {6, 7, 4, 5};

int component_between(const CellTopology& topo, int a, int b) {
    for (int c = 0; c < topo.component_count; ++c) {
        const CellComponent& comp = topo.components[c];
        if ((comp.positive_region == a && comp.negative_region == b) ||
            (comp.positive_region == b && comp.negative_region == a))
            return c;
    }
    return -1;
}

// Crossings of f with one ray stretch [lo, hi] of the cubic along
// begin → end, whose end regions are known. Appends assigned crossings.
template <class Sink>
void crossings_on_stretch(const CellValues& t, const CellTopology& topo, const Cubic& c,
                          const Eigen::Vector3d& begin, const Eigen::Vector3d& end,
                          double lo, double hi, std::optional<double> value_lo,
                          std::optional<double> value_hi, int region_lo, int region_hi,
                          PlacementStats& stats, Sink&& sink) {
    const CubicRoots roots = solve_cubic(
        c, {.lo = lo, .hi = hi, .value_at_lo = value_lo, .value_at_hi = value_hi});
    // Region of each root-free stretch: known at the ends, exact region_at
    // at interior midpoints.
    std::array<int, 4> region{};
    region[0] = region_lo;
    region[roots.count] = region_hi;
    for (int i = 1; i < roots.count; ++i) {
        const double mid = 0.5 * (roots.t[i - 1] + roots.t[i]);
        const Eigen::Vector3d p = begin + mid * (end - begin);
        if (roots.t[i - 1] != roots.t[i]) {
            region[i] = region_at(topo, t, p);
            continue;
        }
        // A double root: the stretch between is the touching point itself,
        // a sliver of the sign opposite to its neighbours (iso − 0⁺). Find
        // that sliver's region just off the touching point along ±∇f; the
        // nudge (1e-9 cell units) is far above rounding, far below features.
        const TrilinearMonomials m = trilinear_monomials(t);
        const Eigen::Vector3d g = trilinear_gradient(m, p);
        const bool sliver_positive = !(topo.positive_region_mask >> region[i - 1] & 1);
        Eigen::Vector3d nudge;
        if (g.norm() > 1e-12 * value_scale(t)) {
            nudge = (sliver_positive ? 1e-9 : -1e-9) * g.normalized();
        } else {
            // The ray touches the surface at a critical point (an exactly
            // tied body saddle): f grows quadratically along the Hessian's
            // extreme eigenvector, so step 1e-5 (f change ~1e-10·|λ|).
            Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
            eig.computeDirect(trilinear_hessian(m, p));
            nudge = 1e-5 * eig.eigenvectors().col(sliver_positive ? 2 : 0);
        }
        region[i] = region_at(topo, t, (p + nudge).cwiseMax(0.0).cwiseMin(1.0));
    }
    for (int i = 0; i < roots.count; ++i) {
        const int comp = component_between(topo, region[i], region[i + 1]);
        if (comp < 0) {
            // A double root whose middle stretch has no extent: with exact
            // ties (iso − 0⁺) it is two crossings of two components and the
            // tangent point's own region tells them apart; after rounding
            // it can land in its neighbours' region and is dropped.
            const bool tangent = (i > 0 && roots.t[i - 1] == roots.t[i]) ||
                                 (i + 1 < roots.count && roots.t[i + 1] == roots.t[i]);
            ++(tangent ? stats.tangent_roots : stats.unassigned_crossings);
            continue;
        }
        CellPoint p;
        p.t = roots.t[i];
        p.ray_begin = begin;
        p.ray_end = end;
        p.p_local = begin + p.t * (end - begin);
        p.component = std::int8_t(comp);
        sink(p, i == 0, i == roots.count - 1);
    }
}


// The loop's edge crossings (linear interpolation on each cut edge), in
// loop order; returns their centroid.
Eigen::Vector3d loop_rim(const CellValues& t, const CellLoop& loop,
                         std::array<Eigen::Vector3d, 12>& rim) {
    Eigen::Vector3d q = Eigen::Vector3d::Zero();
    for (int i = 0; i < loop.edge_count; ++i) {
        const int e = loop.edges[i];
        const int a = cube::kEdgeCorners[e][0], b = cube::kEdgeCorners[e][1];
        const double s = t[a] / (t[a] - t[b]);
        rim[std::size_t(i)] =
            corner_position(a) + s * (corner_position(b) - corner_position(a));
        q += rim[std::size_t(i)];
    }
    return q / double(loop.edge_count);
}


// PlacementParams::fit_cone, a local search. Each round starts from a
// centre (the centroid q, then the best point so far) and tries an
// axis-parallel line through points on the segments from the centre toward
// the midpoint of each chord whose triangle is thin: a point nearer a short
// chord sees it at a wider angle. Along an axis-parallel line the trilinear
// field is linear, so each line holds at most one root, found by one
// division; with one component in the cell, every root is that component's.
// The first best candidate in that order wins, and the first with no thin
// triangle ends the search, so the choice is a function of the cell alone.
void fit_cone(const CellValues& t, const CellLoop& loop,
              const std::array<Eigen::Vector3d, 12>& rim, const Eigen::Vector3d& q,
              const PlacementParams& params, CellPoint& found, PlacementStats& stats) {
    const int n = loop.edge_count;
    const double fit = kConeFitCosine;
    std::array<detail::ConeChord, 12> chord_store;
    for (int i = 0; i < n; ++i)
        chord_store[std::size_t(i)] =
            detail::cone_chord(rim[std::size_t(i)].cwiseProduct(params.spacing),
                               rim[std::size_t((i + 1) % n)].cwiseProduct(params.spacing));
    const std::span<const detail::ConeChord> chords(chord_store.data(), std::size_t(n));
    auto best = detail::cone_score(found.p_local.cwiseProduct(params.spacing), chords, fit);
    if (best.thin == 0) return;
    bool moved = false;
    const TrilinearMonomials m = trilinear_monomials(t);
    for (int round = 0; round < detail::kConeFitRounds && best.thin > 0; ++round) {
        const Eigen::Vector3d centre = round == 0 ? q : found.p_local;
        const Eigen::Vector3d apex = found.p_local.cwiseProduct(params.spacing);
        bool improved = false;
        for (int i = 0; i < n; ++i) {
            const detail::ConeChord& c = chords[std::size_t(i)];
            if (detail::smallest_angle_cosine((c.p - apex).squaredNorm(),
                                              (c.q - apex).squaredNorm(), c.length2) <= fit)
                continue;
            const Eigen::Vector3d mid =
                0.5 * (rim[std::size_t(i)] + rim[std::size_t((i + 1) % n)]);
            for (double s : detail::kConeFitSteps) {
                const Eigen::Vector3d from = centre + s * (mid - centre);
                // The axis along which f changes fastest there: its line
                // meets the surface nearest `from`.
                Eigen::Index axis = 0;
                trilinear_gradient(m, from).cwiseAbs().maxCoeff(&axis);
                Eigen::Vector3d p0 = from, p1 = from;
                p0[axis] = 0.0;
                p1[axis] = 1.0;
                const double f0 = trilinear(t, p0), f1 = trilinear(t, p1);
                if ((f0 < 0.0) == (f1 < 0.0)) continue;
                Eigen::Vector3d p = p0;
                p[axis] = f0 / (f0 - f1);
                if (depth_in_cell(p) < params.cone_min_depth) continue;
                const auto w = detail::cone_score(p.cwiseProduct(params.spacing), chords, fit,
                                                  best.thin);
                if (!(w < best)) continue;
                best = w;
                improved = true;
                found.ray_begin = p0;
                found.ray_end = p1;
                found.t = p[axis];
                found.p_local = p;
                found.diagonal = -1;
                if (best.thin == 0) break;
            }
            if (best.thin == 0) break;
        }
        moved |= improved;
        if (!improved) break;
    }
    found.is_cone_fit = moved;
    stats.cone_refits += moved;
}

}  // namespace

DiagonalCrossings diagonal_crossings(const CellValues& t, const CellTopology& topo) {
    DiagonalCrossings out;
    for (int d = 0; d < 4; ++d) {
        const int start = d, end = kDiagonalEnd[d];
        const Cubic c = diagonal_cubic(t, start);
        const Eigen::Vector3d a = corner_position(start), b = corner_position(end);
        const auto add = [&](CellPoint p, bool, bool) {
            p.diagonal = std::int8_t(d);
            out.crossings[out.count++] = p;
        };
        crossings_on_stretch(t, topo, c, a, b, 0.0, 0.5, t[start], topo.centre_value,
                             topo.corner_region[start], topo.centre_region, out.stats, add);
        crossings_on_stretch(t, topo, c, a, b, 0.5, 1.0, topo.centre_value, t[end],
                             topo.centre_region, topo.corner_region[end], out.stats, add);
    }
    out.stats.crossings = out.count;
    return out;
}

namespace {

// The diagonal crossings of a cell and the P6 choice of one crossing per
// component (index into `all`, or -1).
struct DiagonalChoice {
    DiagonalCrossings all;
    std::array<int, kMaxComponents> chosen{};
};

DiagonalChoice choose_diagonal_points(const CellValues& t, const CellTopology& topo,
                                      PlacementStats& stats) {
    DiagonalChoice out;
    DiagonalCrossings& all = out.all;
    // 1. All diagonal crossings, and per corner the one nearest to it on
    //    its half-diagonal to the centre (index into `all`, or -1).
    std::array<int, 8> nearest;
    nearest.fill(-1);
    for (int d = 0; d < 4; ++d) {
        const int start = d, end = kDiagonalEnd[d];
        const Cubic c = diagonal_cubic(t, start);
        const Eigen::Vector3d a = corner_position(start), b = corner_position(end);
        const auto add_lower = [&](CellPoint p, bool first, bool) {
            p.diagonal = std::int8_t(d);
            if (first) nearest[start] = all.count;
            all.crossings[all.count++] = p;
        };
        const auto add_upper = [&](CellPoint p, bool, bool last) {
            p.diagonal = std::int8_t(d);
            if (last) nearest[end] = all.count;
            all.crossings[all.count++] = p;
        };
        crossings_on_stretch(t, topo, c, a, b, 0.0, 0.5, t[start], topo.centre_value,
                             topo.corner_region[start], topo.centre_region, all.stats,
                             add_lower);
        crossings_on_stretch(t, topo, c, a, b, 0.5, 1.0, topo.centre_value, t[end],
                             topo.centre_region, topo.corner_region[end], all.stats,
                             add_upper);
    }
    stats.crossings += all.count;
    stats.tangent_roots += all.stats.tangent_roots;
    stats.unassigned_crossings += all.stats.unassigned_crossings;

    // 2. The region tree rooted at the centre's region: parent component of
    //    each region, by breadth-first search over the components.
    std::array<int, kMaxRegions> parent_component;
    parent_component.fill(-1);
    {
        std::array<int, kMaxRegions> queue{};
        std::uint8_t seen = std::uint8_t(1u << topo.centre_region);
        int head = 0, tail = 0;
        queue[tail++] = topo.centre_region;
        while (head < tail) {
            const int r = queue[head++];
            for (int c = 0; c < topo.component_count; ++c) {
                const CellComponent& comp = topo.components[c];
                const int other = comp.positive_region == r   ? comp.negative_region
                                  : comp.negative_region == r ? comp.positive_region
                                                              : -1;
                if (other < 0 || (seen >> other & 1)) continue;
                seen |= std::uint8_t(1u << other);
                parent_component[other] = c;
                queue[tail++] = other;
            }
        }
    }

    // 3. P6 (docs/method.md): one crossing per non-central region → its parent component.
    std::array<int, kMaxComponents>& chosen = out.chosen;
    chosen.fill(-1);
    for (int r = 0; r < topo.region_count; ++r) {
        if (r == topo.centre_region) continue;
        int corner = 0;
        while (topo.corner_region[corner] != r) ++corner;
        const int k = nearest[corner];
        const int comp = parent_component[r];
        if (comp >= 0 && k >= 0 && all.crossings[k].component == comp && chosen[comp] < 0)
            chosen[comp] = k;
    }
    for (int c = 0; c < topo.component_count; ++c) {
        if (chosen[c] >= 0) continue;
        ++stats.p6_fallbacks;
        for (int k = 0; k < all.count && chosen[c] < 0; ++k)
            if (all.crossings[k].component == c) chosen[c] = k;
    }
    return out;
}

}  // namespace

CellPoints place_cell_points(const CellCorners& cell, const CellTopology& topo,
                             const PlacementParams& params) {
    CellPoints out;
    place_cell_points(cell, topo, params, out);
    return out;
}

void place_cell_points(const CellCorners& cell, const CellTopology& topo,
                       const PlacementParams& params, CellPoints& out) {
    out.count = 0;
    out.stats = {};
    if (topo.component_count == 0) return;
    const CellValues t = relative_values(cell);

    const auto emit = [&](CellPoint p, int loop) {
        p.cell = params.cell;
        p.loop = std::int8_t(loop);
        if (out.count < kMaxCellPoints) out.points[out.count++] = p;
    };

    if (params.mode == PlacementMode::Diagonal) {
        const DiagonalChoice diag = choose_diagonal_points(t, topo, out.stats);
        const DiagonalCrossings& all = diag.all;
        const std::array<int, kMaxComponents>& chosen = diag.chosen;
        // One point per disk-like component, the ring for multi-loop ones.
        for (int c = 0; c < topo.component_count; ++c) {
            const CellComponent& comp = topo.components[c];
            if (comp.loop_count == 1) {
                if (chosen[c] < 0) continue;
                CellPoint p = all.crossings[chosen[c]];
                if (params.fit_cone && topo.component_count == 1 && topo.loop_count == 1) {
                    std::array<Eigen::Vector3d, 12> rim;
                    const Eigen::Vector3d q = loop_rim(t, topo.loops[0], rim);
                    fit_cone(t, topo.loops[0], rim, q, params, p, out.stats);
                }
                emit(p, comp.loops[0]);
                continue;
            }
            for (int k = 0; k < all.count; ++k) {
                if (all.crossings[k].component != c) continue;
                CellPoint p = all.crossings[k];
                p.is_ring = true;
                emit(p, -1);
            }
        }
        return;
    }

    // Projected: per loop, a ray along ∇f from the centroid of its edge
    // crossings, clipped to the cell. The diagonal points are only needed
    // when that ray misses, so they are computed on first use.
    detail::Deferred<DiagonalChoice> diag;
    const TrilinearMonomials m = trilinear_monomials(t);
    for (int l = 0; l < topo.loop_count; ++l) {
        const CellLoop& loop = topo.loops[l];
        const int comp = loop.component;
        std::array<Eigen::Vector3d, 12> rim;
        const Eigen::Vector3d q = loop_rim(t, loop, rim);
        // The surface point of this loop's component nearest `from` on the
        // line from + s·dir clipped to the cell, if any.
        const auto try_ray = [&](const Eigen::Vector3d& from, const Eigen::Vector3d& dir,
                                 CellPoint& found) {
            double s_min = -std::numeric_limits<double>::infinity();
            double s_max = std::numeric_limits<double>::infinity();
            for (int axis = 0; axis < 3; ++axis) {
                if (dir[axis] == 0.0) continue;
                const double s0 = -from[axis] / dir[axis];
                const double s1 = (1.0 - from[axis]) / dir[axis];
                s_min = std::max(s_min, std::min(s0, s1));
                s_max = std::min(s_max, std::max(s0, s1));
            }
            if (!std::isfinite(s_min) || !std::isfinite(s_max) || !(s_max > s_min))
                return false;
            const Eigen::Vector3d begin =
                (from + s_min * dir).cwiseMax(0.0).cwiseMin(1.0);
            const Eigen::Vector3d end = (from + s_max * dir).cwiseMax(0.0).cwiseMin(1.0);
            const double t_q = -s_min / (s_max - s_min);
            double best_distance = std::numeric_limits<double>::infinity();
            PlacementStats scratch;
            crossings_on_stretch(t, topo, segment_cubic(m, begin, end), begin, end, 0.0,
                                 1.0, std::nullopt, std::nullopt, region_at(topo, t, begin),
                                 region_at(topo, t, end), scratch,
                                 [&](const CellPoint& p, bool, bool) {
                                     if (p.component != comp) return;
                                     const double d = std::abs(p.t - t_q);
                                     if (d < best_distance) best_distance = d, found = p;
                                 });
            return std::isfinite(best_distance);
        };
        CellPoint found;
        if (try_ray(q, trilinear_gradient(m, q), found)) {
            if (params.fit_cone && topo.component_count == 1 && topo.loop_count == 1)
                fit_cone(t, loop, rim, q, params, found, out.stats);
            emit(found, l);
            continue;
        }
        // The gradient line missed this component (it can leave the cell
        // first, or only meet another sheet): aim at the component's
        // diagonal point instead, which that line is guaranteed to contain.
        ++out.stats.projected_fallbacks;
        const DiagonalChoice& choice = diag.get_or_build(
            [&] { return choose_diagonal_points(t, topo, out.stats); });
        const int k = choice.chosen[comp];
        if (k < 0) continue;
        const CellPoint& diagonal_point = choice.all.crossings[k];
        if ((diagonal_point.p_local - q).norm() > 0.0 &&
            try_ray(q, diagonal_point.p_local - q, found)) {
            emit(found, l);
            continue;
        }
        ++out.stats.diagonal_fallbacks;
        CellPoint p = diagonal_point;
        p.is_fallback = true;
        emit(p, l);
    }
}

}  // namespace isoray
