#pragma once
// Internal to score_quality: what its four sections (score_topology.cpp,
// score_shape.cpp, score_accuracy.cpp, score_self_intersections.cpp) share:
// the triangulated faces, CGAL's kernel, grains and tolerances, and each
// section's entry point.

#include "engine/quality/score_quality.h"
#include "engine/detail/stopwatch.h"

#include "engine/detail/union_find.h"
#include "engine/mesh/triangles_intersect.h"
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/box_intersection_d.h>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <span>
#include <functional>
#include <utility>
#include "engine/cell/cell_field.h"
#include "engine/cell/cube.h"
#include "engine/exceptions.h"
#include "engine/volume/generate_volume.h"
#include "engine/mesh/split_quads.h"

namespace isoray::detail {


using Eigen::Vector3d;
using Tri = std::array<std::uint32_t, 3>;

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CPoint = Kernel::Point_3;
using CTriangle = Kernel::Triangle_3;
using CSegment = Kernel::Segment_3;
using TriangleIter = std::vector<CTriangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIter>;
using AabbTree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

// Items per task for the per-point and per-triangle loops: each item costs
// a few µs (a Newton projection or a tree query), so 1024 items amortise the
// task overhead while leaving enough chunks for 2–16 threads on 10⁵+ items.
constexpr std::size_t kGrain = 1024;

constexpr double kRad2Deg = 180.0 / std::numbers::pi;
constexpr double kDegenerateRelativeArea = 1e-12;
constexpr int kMaxNewtonSteps = 32;
constexpr double kNewtonToleranceVoxels = 1e-9;
constexpr double kFiniteDifferenceVoxels = 1e-5;
constexpr int kMinAngleBins = 60;


inline CPoint to_cgal(const Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// --- triangle geometry ----------------------------------------------------

struct TriangleShape {
    double min_angle = 0.0;  // degrees
    double max_angle = 180.0;
    double mean_ratio = 0.0;
    double radius_ratio = 0.0;
};

inline TriangleShape triangle_shape(const Vector3d& a, const Vector3d& b,
                             const Vector3d& c) {
    const Vector3d ab = b - a, bc = c - b, ca = a - c;
    const double twice_area = ab.cross(-ca).norm();
    TriangleShape s;
    if (!(twice_area > 0.0)) return s;
    // atan2(|u × v|, u · v) is accurate for angles near 0° and 180°.
    const auto angle = [](const Vector3d& u, const Vector3d& v) {
        return std::atan2(u.cross(v).norm(), u.dot(v)) * kRad2Deg;
    };
    const double A = angle(ab, -ca), B = angle(bc, -ab), C = angle(ca, -bc);
    s.min_angle = std::min({A, B, C});
    s.max_angle = std::max({A, B, C});
    const double l0 = ab.norm(), l1 = bc.norm(), l2 = ca.norm();
    const double area = 0.5 * twice_area;
    s.mean_ratio = 4.0 * std::sqrt(3.0) * area /
                   (ab.squaredNorm() + bc.squaredNorm() + ca.squaredNorm());
    const double semi = 0.5 * (l0 + l1 + l2);
    // 2r/R with r = A/s and R = l0·l1·l2/(4A).
    s.radius_ratio = 8.0 * area * area / (semi * l0 * l1 * l2);
    return s;
}

// Triangles of the mesh: its triangles, then two per quad split as
// split_quads splits them. `face_of[t]` is the face.
struct TriangleSoup {
    std::vector<Tri> tris;
    std::vector<std::uint32_t> face_of;
};

inline TriangleSoup triangulate(const IndexedMesh& m) {
    TriangleSoup s;
    s.tris.reserve(m.triangles.size() + 2 * m.quads.size());
    s.face_of.reserve(s.tris.capacity());
    std::uint32_t f = 0;
    for (const auto& t : m.triangles) {
        s.tris.push_back(t);
        s.face_of.push_back(f++);
    }
    const auto& P = m.points_world;
    for (const auto& q : m.quads) {
        if (!splits_along_ac(P[q[0]], P[q[1]], P[q[2]], P[q[3]])) {
            s.tris.push_back({q[1], q[2], q[3]});
            s.tris.push_back({q[1], q[3], q[0]});
        } else {
            s.tris.push_back({q[0], q[1], q[2]});
            s.tris.push_back({q[0], q[2], q[3]});
        }
        s.face_of.push_back(f);
        s.face_of.push_back(f++);
    }
    return s;
}

// Calls f(face_index, span of its vertex indices) for every face.
template <class F>
inline void for_each_face(const IndexedMesh& m, const F& f) {
    std::uint32_t i = 0;
    for (const auto& t : m.triangles) f(i++, std::span<const std::uint32_t>(t));
    for (const auto& q : m.quads) f(i++, std::span<const std::uint32_t>(q));
}


// --- topology ---------------------------------------------------------------

struct EdgeRecord {
    std::uint32_t a = 0, b = 0;  // a ≤ b
    int uses = 0;
    int forward = 0;  // uses running a → b with a < b
};


// score_topology.cpp
// Canonical vertex per position: the smallest index at the same position.
std::vector<std::uint32_t> canonical_vertices(const IndexedMesh& m, std::size_t* coincident);
TopologyReport score_topology(const IndexedMesh& m, ExecutionPolicy policy, std::vector<EdgeRecord>* edges_out);

// score_shape.cpp
ShapeReport score_shape(const IndexedMesh& m, const TriangleSoup& soup, const std::vector<EdgeRecord>& edges, double voxel, ExecutionPolicy policy);

// score_accuracy.cpp
// Count, max, p99 (nearest rank), rms and mean of distances d (voxels).
DistanceStats distance_stats(const std::vector<double>& d, std::size_t failed);
void score_references(const IndexedMesh& mesh, const TriangleSoup& soup,
                      const QualityParams& params, QualityReport& r);

// score_self_intersections.cpp
SelfIntersectionReport score_self_intersections(const IndexedMesh& m, const TriangleSoup& soup);

}  // namespace isoray::detail
