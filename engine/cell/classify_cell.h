#pragma once
//! \file
//! \brief Exact topology of the trilinear isosurface inside one cell: sign
//! case, symmetry classes, face and interior tests, regions, surface
//! components and their boundary loops, and the configuration among the 31
//! (Sreevalsan-Nair, Linsen & Hamann, JVRB 2007 §3–4; Nielson 2003's three
//! levels).
//!
//! **Levels.**
//! 1. Vertex signs: corner k is positive iff value_k ≥ iso.
//! 2. Face test (asymptotic decider, Nielson & Hamann 1991), from the face's
//!    own four values only: on an ambiguous face, with P the product of the
//!    positive diagonal pair's T and N that of the negative pair, the
//!    positive pair is joined across the face iff P ≥ N (⇔ saddle value
//!    γ ≥ iso). P and N are products of the same doubles in both cells that
//!    share the face, so neighbours always agree.
//! 3. Interior test (body saddles): the trilinear field has
//!    at most two body critical points, S± = shift point ∓ a7·X·(1/β1, 1/β2,
//!    1/β3); for a7 = 0 at most one, from a 3×3 linear system. A saddle whose
//!    Hessian determinant is > 0 has two *positive* lobes (f ≈ v + λx² − …),
//!    one with determinant < 0 two negative lobes. By Morse theory on the
//!    closed cube (no interior extrema; edge and corner strata only give
//!    births), the sign set {f ≥ iso} gains connections through the interior
//!    exactly at the positive-lobed saddles strictly inside (0,1)³ with
//!    value ≥ iso, and {f < iso} at the negative-lobed ones with value < iso.
//!    Such a saddle joins the face-level groups its two lobes reach. Those
//!    are found at the saddle's own level v (where the lobes are still
//!    separate pieces of {f ≷ v}): the slice walk of `region_at`, applied to
//!    T − v at S ± δe (e the lobe eigenvector, δ small enough that f stays
//!    beyond v along the segment), reaches a corner beyond v in each lobe;
//!    at iso those two corners are connected through S. (At iso itself the
//!    saddle's neighbourhood is one ball and cannot tell the lobes apart.)
//!    DeVella's necklace test alone is *not* used.
//!
//! **Degeneracy policy** (symbolic perturbation iso → iso − 0⁺, i.e. every
//! value equal to iso counts as positive, consistently):
//! - corners with value == iso are positive;
//! - face saddle == iso (P == N): the positive pair is joined;
//! - body saddle value == iso: a positive-lobed saddle joins, a negative-lobed
//!   one does not;
//! - a7 = 0 (all four diagonals quadratic): the single body critical point
//!   solves a linear system; if its determinant 2·a4·a5·a6 is 0, or for
//!   a7 ≠ 0 some β_i = 0, the critical set is empty or a curve, no isolated
//!   saddle exists and no interior connection is made;
//! - a saddle exactly on the cell boundary is left to the face test (it is
//!   then that face's saddle), so only strictly interior saddles count;
//! - the centre on the surface (mean of T == 0) is a positive point.
//!
//! **Components and loops.** Regions (connected sign sets, each holding ≥ 1
//! corner, P5 (i) of docs/method.md) and components form a tree: every component
//! separates exactly two regions, so a component is identified by its
//! (positive region, negative region) pair and there are regions − 1 of them.
//! Each cut edge (corners of opposite sign) is crossed by exactly one
//! component, the one between its corners' regions. On each face the cut
//! edges pair into contour segments (ambiguous faces by the decider above);
//! chaining segments across faces gives the boundary loops, each a cycle of
//! cut edges, with the face crossed between consecutive edges. A component
//! with 2 loops is a tube (tunnel), a 13.4 sheet has several.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string_view>

#include "engine/cell/cell_field.h"
#include "engine/cell/configuration_table.h"
#include "engine/cell/cube.h"

namespace isoray {

inline constexpr int kMaxRegions = 8;
//! Components ≤ loops ≤ 12 cut edges / 3 edges per loop.
inline constexpr int kMaxComponents = 4;
inline constexpr int kMaxLoops = 4;

//! One boundary loop of a component on the cell's faces.
struct CellLoop {
    std::int8_t component = -1;
    std::uint8_t edge_count = 0;
    //! Cut edges (cube.h edge numbers) in cycle order; direction unspecified.
    std::array<std::int8_t, 12> edges{};
    //! faces[i] is the face (cube.h numbering) whose contour segment joins
    //! edges[i] to edges[(i + 1) % edge_count].
    std::array<std::int8_t, 12> faces{};
};

//! One connected component of the isosurface inside the cell.
struct CellComponent {
    std::int8_t positive_region = -1;
    std::int8_t negative_region = -1;
    std::uint8_t loop_count = 0;
    std::array<std::int8_t, kMaxLoops> loops{};  //!< indices into loops
    std::uint16_t edge_mask = 0;                 //!< bit e: crosses edge e
};

//! A body critical point of the trilinear field (step 3 above).
struct BodySaddle {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  //!< cell-local
    double value = 0.0;              //!< f − iso there, field units
    bool has_positive_lobes = false;  //!< Hessian determinant > 0
    bool is_inside = false;           //!< strictly inside (0, 1)³
    bool joins = false;               //!< made an interior connection
};

//! Everything the mesher needs about one cell. Fixed capacity, no heap.
struct CellTopology {
    cube::SignCase sign_case = 0;  //!< bit k ⇔ corner k positive
    std::uint8_t mc_case = 0;      //!< 0–14, see configuration_table.h
    std::uint8_t sign_class = 0;   //!< 0–13, the paper's sign configurations
    std::uint8_t configuration = 0;  //!< index into kConfigurations

    std::uint8_t ambiguous_faces = 0;  //!< bit f: face f is ambiguous
    //! bit f: ambiguous face f joins its positive diagonal pair (else its
    //! negative pair).
    std::uint8_t faces_joining_positive = 0;

    //! Body critical points, computed only where some sign has two or more
    //! face-level corner groups (elsewhere no interior link is possible).
    std::uint8_t body_saddle_count = 0;
    std::array<BodySaddle, 2> body_saddles{};
    bool has_positive_interior_link = false;  //!< + groups joined in the body
    bool has_negative_interior_link = false;  //!< − groups joined in the body
    //! An interior saddle qualified but its lobes could not be evaluated
    //! robustly (flat Hessian direction); no connection was made.
    bool is_interior_unresolved = false;
    //! The face/link pattern is not one of the 31 (no trilinear field gives
    //! one; counted so tests assert 0); `configuration` then names the
    //! nearest rule.
    bool is_unexpected_pattern = false;

    std::uint8_t region_count = 0;
    //! Region of each corner; regions are numbered by their lowest corner.
    std::array<std::int8_t, 8> corner_region{};
    std::uint8_t positive_region_mask = 0;  //!< bit r: region r is positive

    //! f − iso at (½,½,½) = mean of T, computed by trilinear() so that its
    //! sign is the one region_at and the half-diagonal solves see.
    double centre_value = 0.0;
    std::int8_t centre_region = -1;

    std::uint8_t component_count = 0;
    std::array<CellComponent, kMaxComponents> components{};
    std::uint8_t loop_count = 0;
    std::array<CellLoop, kMaxLoops> loops{};

    std::uint16_t cut_edges = 0;  //!< bit e: edge e has a sign change
    std::array<std::int8_t, 12> edge_component{};  //!< -1 if not cut
    std::array<std::int8_t, 12> edge_loop{};       //!< -1 if not cut

    std::string_view configuration_name() const {
        return kConfigurations[configuration].name;
    }
    bool is_tunnel() const {
        return has_positive_interior_link || has_negative_interior_link;
    }
};

struct ClassifyParams {
    //! Where the two lobes of an interior saddle are probed, as a fraction
    //! (0, 1) of the safe length min(distance to the cell boundary,
    //! λ / (2|c3|)) along the lobe eigenvector (cell units).
    double lobe_probe_fraction = 0.25;
};

//! Classifies one cell.
//! \pre all values and the isovalue finite.
CellTopology classify_cell(const CellCorners& cell,
                           const ClassifyParams& params = {});
//! The same into `out` (every field written): a caller that keeps one
//! CellTopology per task copies a sign-determined case's 288-byte template
//! once instead of twice (into the result, then into its own).
void classify_cell(const CellCorners& cell, CellTopology& out,
                   const ClassifyParams& params = {});

//! True if the signs alone decide the topology of a cell of this sign case
//! (no ambiguous face, one edge-connected corner group per sign: no face or
//! interior test applies). Such cells are classified from a per-case
//! template; only the centre value and region are computed per cell.
bool sign_determines_topology(cube::SignCase sign_case);

//! The region containing cell-local point p (in the closed cell), or -1 if
//! rounding makes p's sign inconsistent with every reachable corner. Exact:
//! p's sign component in the slice u = p.x is decided by that slice's own
//! asymptotic decider and leads to an x-edge, the edge to a corner.
//! \param values the same T = value − iso the topology was built from.
int region_at(const CellTopology& topology, const CellValues& values,
              const Eigen::Vector3d& p);

//! The two faces (cube.h numbering) bordering edge e.
std::array<int, 2> edge_faces(int e);

}  // namespace isoray
