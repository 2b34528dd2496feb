#pragma once
//! \file
//! \brief Independent mesh checks used as the oracle of every mesh test.
//!
//! These are written to be obviously correct rather than fast: ordered maps,
//! plain loops, no shared code with the extractors. A face is a triangle or a
//! quad of an `IndexedMesh` (triangles first, then quads); its edges are the
//! pairs of cyclically consecutive vertex indices. "Referenced" vertices are
//! those used by at least one face.

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "engine/mesh/indexed_mesh.h"

namespace isoray::test {

using Polygon = std::vector<std::uint32_t>;

//! All faces as vertex-index polygons: triangles, then quads.
inline std::vector<Polygon> faces_of(const IndexedMesh& mesh) {
    std::vector<Polygon> faces;
    faces.reserve(mesh.face_count());
    for (const auto& t : mesh.triangles) faces.push_back({t[0], t[1], t[2]});
    for (const auto& q : mesh.quads) faces.push_back({q[0], q[1], q[2], q[3]});
    return faces;
}

//! An undirected edge, smaller index first.
using Edge = std::pair<std::uint32_t, std::uint32_t>;

//! How often faces use an undirected edge, and how many of those uses run
//! from the smaller to the larger index.
struct EdgeUse {
    int count = 0;
    int forward = 0;
};

//! Use counts of every undirected edge (a face with a repeated index yields
//! an edge (v, v), counted like any other).
inline std::map<Edge, EdgeUse> edge_uses(const IndexedMesh& mesh) {
    std::map<Edge, EdgeUse> uses;
    for (const Polygon& f : faces_of(mesh)) {
        for (std::size_t i = 0; i < f.size(); ++i) {
            const std::uint32_t a = f[i];
            const std::uint32_t b = f[(i + 1) % f.size()];
            EdgeUse& u = uses[{std::min(a, b), std::max(a, b)}];
            ++u.count;
            if (a < b) ++u.forward;
        }
    }
    return uses;
}

//! Every undirected edge lies in exactly two faces (true for an empty mesh).
inline bool is_closed(const IndexedMesh& mesh) {
    for (const auto& [edge, use] : edge_uses(mesh))
        if (use.count != 2) return false;
    return true;
}

//! Edges used by exactly one face (the mesh boundary).
inline std::size_t boundary_edge_count(const IndexedMesh& mesh) {
    std::size_t n = 0;
    for (const auto& [edge, use] : edge_uses(mesh)) n += (use.count == 1);
    return n;
}

//! Edges used by more than two faces, or by two faces in the same direction.
inline std::size_t non_manifold_edge_count(const IndexedMesh& mesh) {
    std::size_t n = 0;
    for (const auto& [edge, use] : edge_uses(mesh))
        n += (use.count > 2 || (use.count == 2 && use.forward != 1));
    return n;
}

//! Faces whose vertex indices are not all distinct.
inline std::size_t repeated_index_face_count(const IndexedMesh& mesh) {
    std::size_t n = 0;
    for (Polygon f : faces_of(mesh)) {
        std::sort(f.begin(), f.end());
        n += (std::adjacent_find(f.begin(), f.end()) != f.end());
    }
    return n;
}

//! Oriented 2-manifold (with or without boundary):
//! * no face repeats a vertex index;
//! * every edge lies in at most 2 faces, and an edge in 2 faces is used once
//!   in each direction (consistent orientation);
//! * the link of every referenced vertex (the edges opposite it in its faces)
//!   is a single cycle (interior vertex) or a single path (boundary vertex),
//!   i.e. connected; with the edge rule above its nodes have degree ≤ 2.
inline bool is_two_manifold(const IndexedMesh& mesh) {
    if (repeated_index_face_count(mesh) != 0) return false;
    if (non_manifold_edge_count(mesh) != 0) return false;

    // Link edges per vertex: for v in face (..., a, v, b, ...) the link edge
    // is {a, b} (for a triangle, the opposite edge).
    std::map<std::uint32_t, std::vector<Edge>> link;
    for (const Polygon& f : faces_of(mesh)) {
        const std::size_t n = f.size();
        for (std::size_t i = 0; i < n; ++i)
            link[f[i]].push_back({f[(i + n - 1) % n], f[(i + 1) % n]});
    }
    for (const auto& [v, edges] : link) {
        // Union-find over the link's nodes (the neighbours of v).
        std::map<std::uint32_t, std::uint32_t> parent;
        auto find = [&](std::uint32_t x) {
            while (parent[x] != x) x = parent[x];
            return x;
        };
        for (const auto& [a, b] : edges) {
            parent.try_emplace(a, a);
            parent.try_emplace(b, b);
        }
        for (const auto& [a, b] : edges) parent[find(a)] = find(b);
        std::size_t roots = 0;
        for (const auto& [node, p] : parent) roots += (node == p);
        if (roots != 1) return false;
    }
    return true;
}

//! Vertices used by at least one face.
inline std::size_t referenced_vertex_count(const IndexedMesh& mesh) {
    std::vector<bool> used(mesh.points_world.size(), false);
    for (const Polygon& f : faces_of(mesh))
        for (std::uint32_t v : f) used.at(v) = true;
    return std::size_t(std::count(used.begin(), used.end(), true));
}

//! χ = V − E + F, V counting referenced vertices only (2 for a sphere, 0 for
//! a torus, 2 − 2g for a closed orientable surface of genus g, summed over
//! components).
inline long long euler_characteristic(const IndexedMesh& mesh) {
    return static_cast<long long>(referenced_vertex_count(mesh)) -
           static_cast<long long>(edge_uses(mesh).size()) +
           static_cast<long long>(mesh.face_count());
}

//! Number of connected components, two faces being connected when they
//! share a vertex (directly or through a chain of faces).
inline std::size_t connected_components(const IndexedMesh& mesh) {
    std::vector<std::uint32_t> parent(mesh.points_world.size());
    std::iota(parent.begin(), parent.end(), std::uint32_t{0});
    auto find = [&](std::uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    std::vector<bool> used(mesh.points_world.size(), false);
    for (const Polygon& f : faces_of(mesh)) {
        for (std::uint32_t v : f) {
            used.at(v) = true;
            parent[find(v)] = find(f[0]);
        }
    }
    std::size_t roots = 0;
    for (std::uint32_t v = 0; v < parent.size(); ++v)
        roots += (used[v] && find(v) == v);
    return roots;
}

//! Newell's vector of a polygon: twice its area times its unit normal, in
//! world units² (for a triangle, (b − a) × (c − a)).
inline Eigen::Vector3d area_vector2(const IndexedMesh& mesh, const Polygon& f) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    const Eigen::Vector3d& o = mesh.points_world.at(f[0]);
    for (std::size_t i = 1; i + 1 < f.size(); ++i)
        n += (mesh.points_world.at(f[i]) - o)
                 .cross(mesh.points_world.at(f[i + 1]) - o);
    return n;
}

//! Relative area below which a face counts as degenerate: area ≤ tolerance ·
//! (longest side)². 1e-12 leaves four orders of magnitude above the rounding
//! of a double cross product (~1e-16 relative), so only faces whose vertices
//! are collinear or coincident up to rounding are flagged, not slivers.
inline constexpr double kDegenerateRelativeArea = 1e-12;

//! Faces with a repeated vertex index or (near) zero area in the sense of
//! kDegenerateRelativeArea (a face whose vertices all coincide counts).
inline std::size_t degenerate_face_count(
    const IndexedMesh& mesh, double relative_area = kDegenerateRelativeArea) {
    std::size_t n = 0;
    for (const Polygon& f : faces_of(mesh)) {
        Polygon sorted = f;
        std::sort(sorted.begin(), sorted.end());
        const bool repeated =
            std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end();
        double longest2 = 0.0;
        for (std::size_t i = 0; i < f.size(); ++i)
            longest2 =
                std::max(longest2, (mesh.points_world.at(f[i]) -
                                    mesh.points_world.at(f[(i + 1) % f.size()]))
                                       .squaredNorm());
        const double area = 0.5 * area_vector2(mesh, f).norm();
        n += (repeated || area <= relative_area * longest2);
    }
    return n;
}

//! Faces with the same vertex set as an earlier face, in either orientation.
inline std::size_t duplicate_face_count(const IndexedMesh& mesh) {
    std::map<Polygon, int> seen;
    std::size_t n = 0;
    for (Polygon f : faces_of(mesh)) {
        std::sort(f.begin(), f.end());
        n += (seen[f]++ > 0);
    }
    return n;
}

//! Vertices whose position exactly equals that of another vertex with a
//! smaller index (a position shared by k vertices counts k − 1).
inline std::size_t coincident_vertex_count(const IndexedMesh& mesh) {
    std::map<std::array<double, 3>, int> seen;
    std::size_t n = 0;
    for (const Eigen::Vector3d& p : mesh.points_world)
        n += (seen[{p.x(), p.y(), p.z()}]++ > 0);
    return n;
}

//! Total face area in world units².
inline double surface_area(const IndexedMesh& mesh) {
    double a = 0.0;
    for (const Polygon& f : faces_of(mesh))
        a += 0.5 * area_vector2(mesh, f).norm();
    return a;
}

//! Signed volume in world units³ by the divergence theorem: Σ over faces
//! (fanned into triangles a, b, c) of a · (b × c) / 6. Positive when the mesh
//! is closed and its faces are counter-clockwise seen from outside (normals
//! outward); for an open mesh the value depends on the origin.
inline double signed_enclosed_volume(const IndexedMesh& mesh) {
    double v = 0.0;
    for (const Polygon& f : faces_of(mesh)) {
        const Eigen::Vector3d& a = mesh.points_world.at(f[0]);
        for (std::size_t i = 1; i + 1 < f.size(); ++i)
            v += a.dot(mesh.points_world.at(f[i]).cross(
                     mesh.points_world.at(f[i + 1]))) /
                 6.0;
    }
    return v;
}

//! One-line summary for failure messages.
inline std::string describe(const IndexedMesh& mesh) {
    std::ostringstream s;
    s << "V=" << mesh.points_world.size() << " F=" << mesh.face_count()
      << " boundary_edges=" << boundary_edge_count(mesh)
      << " non_manifold_edges=" << non_manifold_edge_count(mesh)
      << " chi=" << euler_characteristic(mesh)
      << " components=" << connected_components(mesh);
    return s.str();
}

}  // namespace isoray::test
