#pragma once
//! \file
//! \brief The triangle quality of a cone (an apex joined to chords), as the
//! embedded meshers choose a cone's apex by it: the uniform mesher per cell
//! (place_points.h, PlacementParams::fit_cone) and the adaptive mesher per
//! coarse leaf (adaptive_contour.cpp).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <span>
#include <utility>

namespace isoray::detail {

//! The apex search of both meshers: its rounds, where its lines start (as
//! fractions of the way from the centre to a thin chord's midpoint), and
//! the least depth of a moved apex inside its cell or leaf (finest cells;
//! the callers also keep it twice the float32 margin in). Other vertices
//! keep 0.02 from the boundary; an apex only needs to stay inside its own
//! cone, which no other vertex reaches.
inline constexpr int kConeFitRounds = 3;
inline constexpr std::array<double, 5> kConeFitSteps = {0.3, 0.5, 0.7, 0.85, 0.95};
inline constexpr double kConeMinDepth = 0.002;

//! Cosine of a triangle's smallest angle from its squared side lengths: the
//! angle facing the shortest side, by the law of cosines; 1 when a side at
//! that angle has length 0.
inline double smallest_angle_cosine(double a2, double b2, double c2) {
    if (a2 < c2) std::swap(a2, c2);
    if (b2 < c2) std::swap(b2, c2);
    const double den = a2 * b2;
    return den > 0.0 ? (a2 + b2 - c2) / (2.0 * std::sqrt(den)) : 1.0;
}

//! One chord of a cone, in world units.
struct ConeChord {
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), q = Eigen::Vector3d::Zero();
    double length2 = 0.0;  //!< |p − q|²
};

inline ConeChord cone_chord(const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
    return {p, q, (q - p).squaredNorm()};
}

//! A cone's quality: how many of its triangles have a smallest angle under
//! the threshold, then the cosine of its worst smallest angle. Lower is
//! better in both, compared in that order.
struct ConeScore {
    int thin = 0;
    double worst = -1.0;
    friend bool operator<(const ConeScore& a, const ConeScore& b) {
        return a.thin != b.thin ? a.thin < b.thin : a.worst < b.worst;
    }
};

//! The cone from `apex` over `chords` (world units); `fit_cosine` is the
//! cosine of the threshold angle. Counting stops past `give_up` thin
//! triangles: the score is then only known to lose to one with that many.
inline ConeScore cone_score(const Eigen::Vector3d& apex, std::span<const ConeChord> chords,
                            double fit_cosine, int give_up = INT_MAX) {
    ConeScore s;
    for (const ConeChord& c : chords) {
        const double cosine = smallest_angle_cosine(
            (c.p - apex).squaredNorm(), (c.q - apex).squaredNorm(), c.length2);
        if (cosine > fit_cosine && ++s.thin > give_up) return {s.thin, 1.0};
        s.worst = std::max(s.worst, cosine);
    }
    return s;
}

}  // namespace isoray::detail
