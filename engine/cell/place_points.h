#pragma once
//! \file
//! \brief Points exactly on the trilinear isosurface of one cell, found by
//! intersecting rays with it — no Hermite data, no normals
//! (Sreevalsan-Nair, Linsen & Hamann, GRAPP 2006 / JVRB 2007).
//!
//! **Mode `Diagonal` (the paper's).** The four main diagonals are split at
//! the centre into eight half-diagonals; each is solved with solve_cubic
//! (end signs taken from the corner T and the centre value, so root parity
//! matches the classification bit for bit). Every crossing is assigned to
//! the component between the regions on its two sides along the ray (the
//! region of each root-free stretch is found exactly with region_at).
//! - Disk-like components (one boundary loop) get exactly one point: root
//!   the region tree at the centre's region; for every other region R take
//!   its lowest corner V and the crossing on the half-diagonal V → centre
//!   nearest to V — it lies on the component between R and its parent
//!   (P6 of docs/method.md). If rounding ever breaks P6, the component takes any of its
//!   crossings instead (counted in `p6_fallbacks`).
//! - Multi-loop components (tubes of the ⊙ configurations) get the *ring*
//!   of all their diagonal crossings (P7 of docs/method.md), with loop = -1: which loop a
//!   ring point belongs to is not defined — the ring is the tube's
//!   cross-section and the mesher joins each loop's fan to it.
//! - A tangential double root (a ray touching the surface) is two crossings
//!   at one t (solve_cubic's iso − 0⁺ convention). With exact ties they
//!   belong to two components, told apart by the tangent point's region;
//!   when rounding puts that point in its neighbours' region the pair is
//!   dropped (`tangent_roots`): its sides are then one region.
//!
//! **Mode `Projected`.** One point per boundary loop: from the centroid q of
//! the loop's edge crossings (linear interpolation on each cut edge) a line
//! along ∇f(q) is clipped to the closed cell, f restricted to it is a cubic
//! (segment_cubic) solved by the same solver, and the root nearest q whose
//! two sides are the loop's component's regions is kept. If there is none
//! (∇f(q) = 0, or the line only meets other components) the line from q
//! through the component's diagonal point is used instead, which surely
//! meets it (`projected_fallbacks`); the diagonal point itself is the last
//! resort (`diagonal_fallbacks`, `is_fallback`). The diagonals are solved
//! only for such a cell, so in this mode the diagonal counters of
//! PlacementStats (crossings, tangent_roots, unassigned_crossings,
//! p6_fallbacks) count only cells where a gradient line missed.
//!
//! Every point satisfies |f(p) − iso| ≤ 1e-12·max|T| (tested), lies in the
//! closed cell, and knows its cell, component, loop and ray.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "engine/cell/cell_field.h"
#include "engine/cell/classify_cell.h"
#include "engine/cell/solve_cubic.h"

namespace isoray {

enum class PlacementMode : std::uint8_t { Diagonal, Projected };

struct PlacementParams {
    PlacementMode mode = PlacementMode::Diagonal;
    //! Opaque cell id copied into every point (e.g. the linear cell index).
    std::uint64_t cell = 0;
    //! A cell with one component and one loop (either mode): choose the
    //! point for the cone it spans over its edge crossings, the embedded
    //! mesh's faces in this cell. When that cone has a triangle under
    //! kConeFitAngle, axis-parallel lines through points between the
    //! centroid of the crossings and the cone's thin chords are tried, and
    //! the root whose cone has the fewest such triangles, then the largest
    //! smallest angle, is kept (the first with none ends the search;
    //! `cone_refits`, `is_cone_fit`). Each
    //! candidate is an exact ray point at least `cone_min_depth` inside.
    bool fit_cone = false;
    double cone_min_depth = 0.0;  //!< cell units
    //! World size of a cell per axis, for the angles (world units).
    Eigen::Vector3d spacing = Eigen::Vector3d::Ones();
};

//! Smallest cone angle that the cone fit leaves alone (degrees), and its
//! cosine.
inline constexpr double kConeFitAngle = 10.0;
inline const double kConeFitCosine = std::cos(kConeFitAngle * std::numbers::pi / 180.0);

struct CellPoint {
    Eigen::Vector3d p_local = Eigen::Vector3d::Zero();  //!< cell-local [0,1]³
    //! The ray r(t) = ray_begin + t·(ray_end − ray_begin); p_local = r(t).
    Eigen::Vector3d ray_begin = Eigen::Vector3d::Zero();
    Eigen::Vector3d ray_end = Eigen::Vector3d::Zero();
    double t = 0.0;
    std::uint64_t cell = 0;
    std::int8_t component = -1;
    std::int8_t loop = -1;      //!< -1 for ring points of multi-loop components
    std::int8_t diagonal = -1;  //!< start corner 0–3 of its main diagonal, or -1
    bool is_ring = false;       //!< one of a tube's ring of crossings
    bool is_fallback = false;   //!< projected mode fell back to the diagonal
    bool is_cone_fit = false;   //!< moved by fit_cone (at least cone_min_depth in)
};

struct PlacementStats {
    int crossings = 0;            //!< main-diagonal crossings found
    int tangent_roots = 0;        //!< double roots dropped
    int unassigned_crossings = 0;  //!< crossing sides not a component's pair
    int p6_fallbacks = 0;
    //! Projected loops whose gradient line missed their component; the line
    //! from the centroid through the component's diagonal point was used.
    int projected_fallbacks = 0;
    //! Projected loops that took the diagonal point itself.
    int diagonal_fallbacks = 0;
    //! Cone-fit loops whose point moved to a better cone (see fit_cone).
    int cone_refits = 0;
};

inline constexpr int kMaxCellPoints = 16;

//! Points of one cell. Fixed capacity, no heap.
struct CellPoints {
    std::uint8_t count = 0;
    std::array<CellPoint, kMaxCellPoints> points{};
    PlacementStats stats;
};

//! Places the points of one classified cell.
//! \pre `topology` = classify_cell(cell).
CellPoints place_cell_points(const CellCorners& cell, const CellTopology& topology,
                             const PlacementParams& params = {});
//! The same into `out`, for a caller that reuses one CellPoints across
//! cells: count and stats are reset and points [0, count) are written;
//! entries past count keep what they held. (A fresh CellPoints is 1.5 KB
//! of initialised points, most of a projected cell's stores.)
void place_cell_points(const CellCorners& cell, const CellTopology& topology,
                       const PlacementParams& params, CellPoints& out);

//! All crossings of the four main diagonals with the surface, each with
//! its component (for tests of P5 (docs/method.md) and for the ring).
struct DiagonalCrossings {
    std::uint8_t count = 0;
    std::array<CellPoint, 12> crossings{};
    PlacementStats stats;
};
DiagonalCrossings diagonal_crossings(const CellValues& values,
                                     const CellTopology& topology);

}  // namespace isoray
