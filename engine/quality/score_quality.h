#pragma once
//! \file
//! \brief Stage 8 (score, docs/method.md): mesh quality scoring — topology,
//! triangle shape, accuracy against the volume's trilinear isosurface or an
//! analytic field, and self-intersections. Works on any `IndexedMesh` (from an
//! extractor or read from a PLY/OBJ/OFF file), including non-manifold polygon
//! soups: every count is computed on the indexed faces, never on a half-edge
//! structure.
//!
//! **Faces, edges, vertices.** A face is a triangle or a quad of the mesh
//! (triangles first, then quads). Its edges are its cyclically consecutive
//! vertex pairs; an edge is an unordered pair of vertex indices, so a face
//! with a repeated index yields an edge (v, v) that counts like any other.
//! "Referenced" vertices are those used by at least one face; V in χ counts
//! referenced vertices only.
//!
//! **Triangles for shape and distance.** Quads are split along the diagonal
//! that maximises the smaller of the two triangles' minimum angles (ties: the
//! 0–2 diagonal), the same rule the dual mesher uses; shape distributions are
//! over these triangles. A triangle of zero area (coincident or collinear
//! corners) has minimum angle 0°, maximum angle 180°, mean ratio 0 and
//! radius ratio 0.
//!
//! **Units.** Lengths are reported in *voxels*: world length divided by
//! `QualityReport::voxel_world`, which is the smallest sample spacing of the
//! volume when one is given (else `QualityParams::voxel_world`, else 1, i.e.
//! world units). Angles are in degrees, areas in world units².
//!
//! **Distributions** (`Summary`) give min, p1, p5, median, mean and max;
//! percentiles use the nearest-rank rule on the sorted values (p-th
//! percentile = the ⌈p·n/100⌉-th smallest value; the median is p50).
//!
//! **Accuracy against the trilinear isosurface** (the surface
//! `f̃(p) = iso` of the volume's trilinear interpolant f̃):
//! * per referenced vertex, and per face sample (4 per triangle: the centroid
//!   and the three points with barycentric coordinates (4, 1, 1)/6 and
//!   permutations), the distance to the surface estimated by damped Newton
//!   projection along ∇f̃: q ← q − λ(f̃(q) − iso)·∇f̃/‖∇f̃‖², λ halved until
//!   |f̃ − iso| decreases, until |f̃(q) − iso| / ‖∇f̃(q)‖ < 10⁻⁹ voxel (at most
//!   32 steps); the distance is ‖q − p‖. If that fails (vanishing gradient,
//!   oscillation between cells), the nearest sign change of f̃ − iso along
//!   the line through p in the direction ∇f̃(p), within ±4 voxels, refined
//!   by bisection, gives the distance instead. Both are points on the
//!   surface, so the distance is an upper bound of the true one (and equal
//!   to it to first order near the surface); the distance to the nearest
//!   "fine surface" sample (below) is a third such bound, and the smallest
//!   of them is reported. A point for which Newton and the line search both
//!   fail is counted in `failed` and gets the nearest-sample bound (or, with
//!   no samples, the first-order estimate |f̃(p) − iso| / ‖∇f̃(p)‖). Points
//!   outside the volume's box are clamped into it first;
//! * "fine surface" samples are the crossings of the grid edges (where one
//!   end is ≥ iso and the other is not), which lie exactly on the trilinear
//!   surface; their distance to the mesh is the exact point–triangle
//!   distance to the nearest triangle (CGAL AABB tree);
//! * the two-sided distance pools both sides (face samples → surface and
//!   surface samples → mesh): max is the symmetric Hausdorff estimate;
//! * normal deviation: the angle between each non-degenerate triangle's
//!   normal and −∇f̃ at its centroid (faces are counter-clockwise seen from
//!   the negative side, so a correctly oriented face points along −∇f);
//!   faces deviating by more than 90° are counted as `flipped_faces`.
//!
//! **Accuracy against an analytic field** (a generator's exact field, see
//! `analytic_field_for`): the same quantities, where the distance of a point
//! is |f(p) − iso| when the field is an exact signed distance function
//! (generators `sphere` and `torus`), else the Newton projection above with a
//! central-difference gradient (step 10⁻⁵ voxel). Surface samples are the
//! grid-edge crossings Newton-projected onto the analytic surface.
//!
//! **Self-intersections.** Pairs of faces whose triangles (quads split as
//! above) intersect, decided with CGAL's exact predicates
//! (Exact_predicates_inexact_constructions_kernel) after a box broad phase
//! (CGAL `box_self_intersection_d`). Adjacency is judged on vertex
//! *positions*: vertices at bit-identical positions count as one. Then:
//! * no shared vertex: any contact counts (do_intersect of the triangles);
//! * one shared vertex v: counts iff the edge opposite v in either triangle
//!   meets the other triangle (contact beyond v). Two faces touching only
//!   along collinear edges leaving v are not counted;
//! * a shared edge: counts iff the two faces are coplanar and fold onto the
//!   same side of the edge (overlap);
//! * three shared vertices (duplicate faces, counted elsewhere), the two
//!   halves of one quad, and zero-area triangles are skipped.
//!
//! **Determinism.** Every loop writes into preallocated per-item slots or
//! reduces in fixed chunks; the report is bit-identical for any thread count.

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/mesh/indexed_mesh.h"
#include "engine/volume/volume.h"
#include "octree/parallel.h"

namespace isoray {

//! A scalar field in world coordinates, evaluated concurrently (must be
//! thread-safe and pure).
struct AnalyticField {
    std::function<double(const Eigen::Vector3d& p_world)> value{};
    //! |value(p) − iso| is the exact world distance from p to the surface
    //! value = iso (true for exact signed distance functions).
    bool is_exact_sdf = false;
    std::string name{};  //!< for reports, e.g. "gen:sphere:64"
};

//! The analytic field of a generator spec (`generator_field`); `sphere` and
//! `torus` are flagged as exact SDFs, the others are not (`spheres` is exact
//! only outside both balls). Empty for `random` and for non-generator specs.
std::optional<AnalyticField> analytic_field_for(std::string_view spec);

struct QualityParams {
    //! Volume whose trilinear isosurface `isovalue` is the accuracy
    //! reference; also sets the voxel unit (its smallest spacing).
    std::optional<VolumeView> volume{};
    double isovalue = 0.0;  //!< field units
    //! Analytic reference field (surface value = isovalue).
    std::optional<AnalyticField> field{};
    //! Voxel size in world units when no volume is given (default 1).
    std::optional<double> voxel_world{};
    bool check_self_intersections = true;
    ExecutionPolicy policy = ExecutionPolicy::Parallel;
};

//! Distribution summary (see the file comment for the percentile rule).
struct Summary {
    std::size_t count = 0;
    double min = 0.0;
    double p1 = 0.0;
    double p5 = 0.0;
    double median = 0.0;
    double mean = 0.0;
    double max = 0.0;
    bool operator==(const Summary&) const = default;
};

struct TopologyReport {
    std::size_t vertices = 0;             //!< all points of the mesh
    std::size_t referenced_vertices = 0;  //!< used by at least one face
    std::size_t isolated_vertices = 0;    //!< not used by any face
    std::size_t faces = 0;
    std::size_t triangles = 0;
    std::size_t quads = 0;
    std::size_t edges = 0;           //!< distinct unordered vertex pairs
    std::size_t boundary_edges = 0;  //!< used by exactly one face
    //! Connected components of the graph of boundary edges (a boundary
    //! through a non-manifold vertex joins its loops into one).
    std::size_t boundary_loops = 0;
    std::size_t non_manifold_edges = 0;  //!< used by more than two faces
    //! Used by exactly two faces in the same direction.
    std::size_t inconsistently_oriented_edges = 0;
    //! Referenced vertices whose link (the edges opposite them in their
    //! faces) is not connected: several fans meeting at one point.
    //! Vertices on non-manifold edges are not counted unless pinched too.
    std::size_t non_manifold_vertices = 0;
    //! Faces linked through shared vertices.
    std::size_t components = 0;
    long long euler_characteristic = 0;  //!< V_referenced − E + F
    //! g = (2·components − boundary_loops − χ) / 2, given only for an
    //! oriented 2-manifold (no non-manifold edge or vertex, no inconsistent
    //! edge, no face repeating an index).
    std::optional<long long> genus{};
    std::size_t repeated_index_faces = 0;  //!< a vertex index used twice
    //! Repeated index, or area ≤ 10⁻¹² · (longest side)² (world units).
    std::size_t zero_area_faces = 0;
    //! Faces with the vertex set of an earlier face (either orientation).
    std::size_t duplicate_faces = 0;
    //! Vertices at the exact position of a vertex with a smaller index.
    std::size_t coincident_vertices = 0;
    double area_world = 0.0;  //!< world units²
    bool is_closed = false;   //!< every edge in exactly two faces
    bool is_oriented_two_manifold = false;  //!< the genus condition above
    bool operator==(const TopologyReport&) const = default;
};

struct ShapeReport {
    std::size_t triangles = 0;  //!< after splitting quads
    Summary min_angle_deg;
    Summary max_angle_deg;
    double percent_min_angle_below_1 = 0.0;
    double percent_min_angle_below_10 = 0.0;
    double percent_min_angle_below_20 = 0.0;
    double percent_min_angle_below_30 = 0.0;
    Summary mean_ratio;    //!< 4√3·A / (l₀² + l₁² + l₂²), 1 = equilateral
    Summary radius_ratio;  //!< 2·r_in / R_circum, 1 = equilateral
    //! valence_histogram[k] = referenced vertices with k distinct edge
    //! neighbours (edges of the mesh as given: quads are not split).
    std::vector<std::size_t> valence_histogram;
    //! Minimum-angle histogram, 1° bins: bin b counts triangles with
    //! b ≤ min angle < b + 1 (60 bins; 60° falls in the last).
    std::vector<std::size_t> min_angle_histogram;
    Summary edge_length_voxels;  //!< over distinct edges
    bool operator==(const ShapeReport&) const = default;
};

struct DistanceStats {
    std::size_t samples = 0;
    //! Points whose Newton projection and line search both failed (they
    //! got the nearest-surface-sample bound instead).
    std::size_t failed = 0;
    double max = 0.0;        //!< voxels
    double p99 = 0.0;        //!< voxels (nearest rank, as Summary)
    double rms = 0.0;        //!< voxels
    double mean = 0.0;       //!< voxels
    bool operator==(const DistanceStats&) const = default;
};

struct AccuracyReport {
    std::string reference;  //!< "trilinear" or the analytic field's name
    bool exact_distance = false;  //!< distances are exact (SDF), not Newton
    DistanceStats vertex;           //!< referenced vertices → surface
    DistanceStats mesh_to_surface;  //!< face samples → surface
    DistanceStats surface_to_mesh;  //!< surface samples → mesh (exact)
    DistanceStats two_sided;        //!< both of the above pooled
    Summary normal_deviation_deg;
    std::size_t flipped_faces = 0;  //!< normal deviation > 90°
    bool operator==(const AccuracyReport&) const = default;
};

struct SelfIntersectionReport {
    bool checked = false;
    std::size_t intersecting_face_pairs = 0;
    std::size_t faces_involved = 0;
    std::size_t candidate_pairs = 0;  //!< overlapping boxes examined
    //! The intersecting pairs (face indices in triangles-then-quads order,
    //! smaller first), sorted; for locating defects.
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    bool operator==(const SelfIntersectionReport&) const = default;
};

struct QualityTimings {
    double topology_seconds = 0.0;
    double shape_seconds = 0.0;
    double accuracy_seconds = 0.0;
    double self_intersection_seconds = 0.0;
    bool operator==(const QualityTimings&) const = default;
};

struct QualityReport {
    double voxel_world = 1.0;  //!< world length of one voxel (length unit)
    TopologyReport topology;
    ShapeReport shape;
    std::optional<AccuracyReport> trilinear{};  //!< when a volume is given
    std::optional<AccuracyReport> analytic{};   //!< when a field is given
    SelfIntersectionReport self_intersections;
    QualityTimings timings;
    bool operator==(const QualityReport&) const = default;
};

//! \brief Scores `mesh`; see the file comment for every definition.
//! \throw InvalidInput if a face index is out of range, a point is not
//!        finite, the volume has fewer than 2 samples along an axis or null
//!        data, `isovalue` or `voxel_world` is not finite (or ≤ 0), or the
//!        field has no callable.
QualityReport score_quality(const IndexedMesh& mesh,
                            const QualityParams& params = {});

//! Nearest-rank summary of `values` (sorted in place). Empty → all zero.
Summary summarize(std::vector<double>& values);

}  // namespace isoray
