#pragma once
//! \file
//! \brief Real roots of the cubic that the trilinear field restricts to along
//! a line segment, in particular along the four main diagonals of a cell
//! (Sreevalsan-Nair, Linsen & Hamann, GRAPP 2006 Eq. 4).
//!
//! **Form.** A segment r(t) = A + t(B − A), t ∈ [0, 1], turns f − iso into
//!   p(t) = S0 (1−t)³ + S1 t(1−t)² + S2 t²(1−t) + S3 t³,
//! the paper's S-rule form: along a main diagonal from V, S_k is the sum of
//! T over the corners at Hamming distance k from V. (S0, S1/3, S2/3, S3) are
//! the Bernstein control values, so every evaluation is a convex-like
//! combination of quantities bounded by 8·max|T| and its rounding error stays
//! within a few ulps of max|T| — this is what makes the residual bound
//! |p(t)| ≤ 1e-12·max|T| attainable. The power form G3 t³ + … + G0 is derived
//! from it (G0 = S0, G1 = S1 − 3S0, G2 = S2 − 2S1 + 3S0, G3 = S3 − S2 + S1 − S0).
//!
//! **Which roots.** The solver reports the points where the *sign* of p
//! changes, under the project-wide convention "value ≥ iso is positive",
//! read as the symbolic perturbation iso → iso − 0⁺ (p → p + 0⁺). Hence:
//! - a simple root is reported once;
//! - a tangency touching zero from below (local maximum p = 0) is reported
//!   twice at the same t, one from above (local minimum p = 0) not at all —
//!   the count parity always matches the end signs (P2 of docs/method.md);
//! - a root exactly at an end is reported iff the perturbed sign changes
//!   inside: p(lo) = 0 with p decreasing gives a root at lo.
//! Degree drops (G3 = 0: the a7 = 0 case of all four diagonals; G3 = G2 = 0;
//! p ≡ 0, which has no sign change under the perturbation) need no special
//! branch in the default method.

#include <array>
#include <cstdint>
#include <optional>

#include "engine/cell/cell_field.h"

namespace isoray {

//! A cubic on [0, 1] in S-rule form (see the file comment), field units.
struct Cubic {
    std::array<double, 4> s{};  //!< S0..S3
};

//! Power coefficients g[k] of t^k (field units).
struct CubicPowerForm {
    std::array<double, 4> g{};
};

//! p(t) in S-rule form.
double evaluate(const Cubic& c, double t);
//! dp/dt.
double derivative(const Cubic& c, double t);
CubicPowerForm to_power_form(const Cubic& c);
Cubic from_power_form(const CubicPowerForm& p);

//! The paper's S-rule cubic along the main diagonal from corner `start` to the
//! opposite corner 7 − … (cube::kCornerOffset complemented), t = 0 at `start`.
Cubic diagonal_cubic(const CellValues& t, int start);

//! f − iso along the segment a → b (cell-local points, any length, need not
//! lie in the cell), t = 0 at a, expanded exactly from the monomial form.
Cubic segment_cubic(const TrilinearMonomials& m, const Eigen::Vector3d& a,
                    const Eigen::Vector3d& b);

enum class CubicMethod : std::uint8_t {
    //! Split [lo, hi] at the turning points into monotone pieces, keep the
    //! pieces whose end signs differ, refine each by safeguarded Newton
    //! (bisection whenever a Newton step leaves the bracket or stalls).
    //! Sign-exact by construction; the default.
    Isolation,
    //! The paper's Cardano/Nickalls closed form (GRAPP 2006, Table 1) and
    //! two Newton polish steps, roots filtered to [lo, hi]. Kept for
    //! measurement: near tangencies its count can disagree with the sign
    //! convention above.
    Nickalls,
};

struct SolveCubicParams {
    double lo = 0.0;  //!< parameter interval, 0 ≤ lo < hi ≤ 1 is typical
    double hi = 1.0;
    CubicMethod method = CubicMethod::Isolation;
    //! Values to take the end *signs* from instead of p(lo), p(hi) (field
    //! units). A caller that already owns the exact value at an end — a
    //! corner T_k, or the cell-centre mean — passes it so that the parity of
    //! the reported roots matches its own sign decisions bit for bit.
    std::optional<double> value_at_lo = std::nullopt;
    std::optional<double> value_at_hi = std::nullopt;
};

//! Up to three roots, ascending, with multiplicity as described above.
struct CubicRoots {
    std::array<double, 3> t{};
    int count = 0;
};

//! Roots of p in [lo, hi] (see the file comment for which ones).
//! \pre lo ≤ hi, all inputs finite.
CubicRoots solve_cubic(const Cubic& c, const SolveCubicParams& params = {});

}  // namespace isoray
