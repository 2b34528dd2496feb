#include "engine/adaptive/find_leaves_to_split.h"

#include <CGAL/Simple_cartesian.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "engine/adaptive/detail/vertex_positions.h"
#include "engine/cell/cell_field.h"
#include "engine/cell/cube.h"
#include "engine/cell/surface_distance.h"
#include "engine/detail/tie_depth.h"
#include "engine/mesh/split_quads.h"

namespace isoray {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;

// Leaves per task of the distance test: a coarse leaf holds tens to
// thousands of surface points.
constexpr std::size_t kLeafGrain = 64;

Kernel::Point_3 to_cgal(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// Marks too_far[k] for each coarse leaf k whose faces faces_of(k, out)
// puts in `out` (octree index space) stray farther than the tolerance from
// the exact surface: some point of the leaf's exact surface points
// (FineSurface::points of its cells) farther than it from every triangle,
// or some point of a triangle's samples farther than it from the surface
// (triangle_near_surface). A leaf with no triangle is not judged here.
template <class FacesOf>
void mark_too_far(const OctreeGridSampler& grid, const FineSurface& s,
                  const PlaceLeafVerticesResult& coarse,
                  const LeafDistanceParams& p, const FacesOf& faces_of,
                  std::vector<std::uint8_t>& too_far) {
    if (!(p.tolerance > 0)) return;
    parallel_for(p.policy, coarse.leaves.size(), kLeafGrain,
                 [&](std::size_t b, std::size_t e) {
        std::vector<Kernel::Triangle_3> tris;
        const std::array<long, 3> cell_lo{0, 0, 0};
        const std::array<long, 3> cell_hi{long(s.box.dims_finest[0]), long(s.box.dims_finest[1]),
                                          long(s.box.dims_finest[2])};
        const double tolerance = p.tolerance, bound2 = tolerance * tolerance;
        const auto far_from_faces = [&](const Eigen::Vector3d& x) {
            const Kernel::Point_3 q = to_cgal(x);
            for (const auto& t : tris)
                if (CGAL::squared_distance(q, t) <= bound2) return false;
            return true;
        };
        const auto face_far_from_surface = [&](const Kernel::Triangle_3& t) {
            const auto corner = [&](int i) {
                return Eigen::Vector3d(t[i].x(), t[i].y(), t[i].z());
            };
            return !triangle_near_surface(grid, cell_lo, cell_hi, p.isovalue, corner(0),
                                          corner(1), corner(2), tolerance);
        };
        for (std::size_t k = b; k < e; ++k) {
            tris.clear();
            faces_of(k, tris);
            if (tris.empty()) continue;
            const CoarseLeaf& c = coarse.leaves[k];
            const Eigen::Vector3d* q = s.points.data() + s.point_offset[c.cell_begin];
            const Eigen::Vector3d* end = s.points.data() + s.point_offset[c.cell_end];
            bool far = std::any_of(q, end, far_from_faces);
            for (std::size_t i = 0; i < tris.size() && !far; ++i)
                far = face_far_from_surface(tris[i]);
            too_far[k] = far;
        }
    });
}

// Nothing to split among n coarse leaves.
LeavesToSplit no_leaves_to_split(std::size_t n) {
    return {std::vector<std::uint8_t>(n, 0), std::vector<std::uint8_t>(n, 0),
            std::vector<std::uint8_t>(n, 0)};
}

// Twice the area vector of face f (n = 3 or 4 vertices) at `position`.
template <class Position>
Eigen::Vector3d face_area(const std::uint32_t* f, int n, const Position& position) {
    const auto p = [&](int i) -> Eigen::Vector3d { return position(f[i]); };
    return n == 3 ? Eigen::Vector3d((p(1) - p(0)).cross(p(2) - p(0)))
                  : Eigen::Vector3d((p(2) - p(0)).cross(p(3) - p(1)));
}

// Marks folded[k] for each coarse leaf k one of whose faces (triangles,
// then quads) faces against its surface normal; coarse_of(x) is the coarse
// leaf whose vertex x is, or kNotCoarse.
template <class Position, class CoarseOf>
void mark_folds(const std::vector<std::array<std::uint32_t, 3>>& triangles,
                const std::vector<std::array<std::uint32_t, 4>>& quads,
                const Position& position, const CoarseOf& coarse_of,
                const std::vector<CoarseLeaf>& leaves,
                std::vector<std::uint8_t>& folded) {
    const auto check = [&](const std::uint32_t* f, int n) {
        const Eigen::Vector3d area = face_area(f, n, position);
        for (int i = 0; i < n; ++i) {
            const std::uint32_t k = coarse_of(f[i]);
            if (k != kNotCoarse && !(area.dot(leaves[k].normal_world) > 0))
                folded[k] = 1;
        }
    };
    for (const auto& f : triangles) check(f.data(), 3);
    for (const auto& f : quads) check(f.data(), 4);
}

}  // namespace

LeavesToSplit find_leaves_to_split(const OctreeGridSampler& grid,
                                   const FineSurface& surface,
                                   const octree::Octree& tree,
                                   const PlaceLeafVerticesResult& coarse,
                                   const CollapseFineFacesResult& collapsed,
                                   const IndexedMesh& fine,
                                   const LeafDistanceParams& distance) {
    const std::size_t n = coarse.leaves.size();
    LeavesToSplit r = no_leaves_to_split(n);
    const detail::PlainVertexPosition position{grid, fine.points_world,
                                               collapsed, coarse};
    // A face's vertex in a coarse leaf is that leaf's representative.
    const auto coarse_of = [&](std::uint32_t x) {
        const std::uint32_t l = collapsed.leaf_of[x];
        return l == kNoLeaf ? kNotCoarse : coarse.coarse_of_leaf[l];
    };
    mark_folds(collapsed.triangles, collapsed.quads, position, coarse_of,
               coarse.leaves, r.folded);
    if (!(distance.tolerance > 0)) return r;
    // The faces around each coarse vertex (CSR: count, prefix sum, fill;
    // face f < nt a triangle, else quad f − nt), each once per leaf.
    const std::size_t nt = collapsed.triangles.size();
    std::vector<std::uint32_t> begin(n + 1, 0), faces;
    const auto for_each_leaf_of = [&](const std::uint32_t* f, int m, auto&& g) {
        for (int i = 0; i < m; ++i) {
            const std::uint32_t k = coarse_of(f[i]);
            bool first = k != kNotCoarse;
            for (int j = 0; j < i && first; ++j) first = coarse_of(f[j]) != k;
            if (first) g(k);
        }
    };
    for (const auto& f : collapsed.triangles)
        for_each_leaf_of(f.data(), 3, [&](std::uint32_t k) { ++begin[k + 1]; });
    for (const auto& f : collapsed.quads)
        for_each_leaf_of(f.data(), 4, [&](std::uint32_t k) { ++begin[k + 1]; });
    for (std::size_t k = 0; k < n; ++k) begin[k + 1] += begin[k];
    faces.resize(begin[n]);
    std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
    for (std::size_t i = 0; i < nt; ++i)
        for_each_leaf_of(collapsed.triangles[i].data(), 3,
                         [&](std::uint32_t k) { faces[fill[k]++] = std::uint32_t(i); });
    for (std::size_t i = 0; i < collapsed.quads.size(); ++i)
        for_each_leaf_of(collapsed.quads[i].data(), 4, [&](std::uint32_t k) {
            faces[fill[k]++] = std::uint32_t(nt + i);
        });
    const auto index = [&](std::uint32_t x) { return grid.to_index(position(x)); };
    mark_too_far(
        grid, surface, coarse, distance,
        [&](std::size_t k, std::vector<Kernel::Triangle_3>& out) {
            for (std::uint32_t i = begin[k]; i < begin[k + 1]; ++i) {
                const std::uint32_t f = faces[i];
                if (f < nt) {
                    const auto& t = collapsed.triangles[f];
                    out.emplace_back(to_cgal(index(t[0])), to_cgal(index(t[1])),
                                     to_cgal(index(t[2])));
                    continue;
                }
                const auto& q = collapsed.quads[f - nt];
                const Eigen::Vector3d w[4] = {position(q[0]), position(q[1]),
                                              position(q[2]), position(q[3])};
                Kernel::Point_3 c[4];
                for (int j = 0; j < 4; ++j) c[j] = to_cgal(grid.to_index(w[j]));
                if (splits_along_ac(w[0], w[1], w[2], w[3])) {
                    out.emplace_back(c[0], c[1], c[2]);
                    out.emplace_back(c[0], c[2], c[3]);
                } else {
                    out.emplace_back(c[0], c[1], c[3]);
                    out.emplace_back(c[1], c[2], c[3]);
                }
            }
        },
        r.too_far);
    // A plain leaf's faces reach its neighbours' vertices, so a leaf can
    // fail for a coarser neighbour's sake: then the coarsest leaves around
    // it are split instead (each round, the coarsest leaves involved get
    // finer, so this ends).
    std::vector<std::uint8_t> blamed(n, 0);
    const auto level = [&](std::uint32_t k) {
        return int(tree.leaves()[coarse.leaves[k].leaf].level);
    };
    for (std::uint32_t k = 0; k < n; ++k) {
        if (!r.too_far[k]) continue;
        int coarsest = level(k);
        const auto visit = [&](auto&& g) {
            for (std::uint32_t i = begin[k]; i < begin[k + 1]; ++i) {
                const std::uint32_t f = faces[i];
                const std::uint32_t* v = f < nt ? collapsed.triangles[f].data()
                                                : collapsed.quads[f - nt].data();
                for (int j = 0; j < (f < nt ? 3 : 4); ++j)
                    if (const std::uint32_t c = coarse_of(v[j]); c != kNotCoarse) g(c);
            }
        };
        visit([&](std::uint32_t c) { coarsest = std::min(coarsest, int(level(c))); });
        if (coarsest == level(k)) {
            blamed[k] = 1;
            continue;
        }
        visit([&](std::uint32_t c) {
            if (level(c) == coarsest) blamed[c] = 1;
        });
    }
    r.too_far = std::move(blamed);
    return r;
}

LeavesToSplit find_leaves_to_split(const OctreeGridSampler& grid,
                                   const FineSurface& surface,
                                   const octree::Octree& tree,
                                   const PlaceLeafVerticesResult& coarse,
                                   const CollapseEmbeddedResult& collapsed,
                                   const IndexedMesh& fine, double margin,
                                   const LeafDistanceParams& distance) {
    const std::size_t n = coarse.leaves.size();
    LeavesToSplit r = no_leaves_to_split(n);
    for (std::uint32_t l : collapsed.bad_leaves)
        if (coarse.coarse_of_leaf[l] != kNotCoarse) r.unembedded[coarse.coarse_of_leaf[l]] = 1;
    const int depth = tree.depth();
    for (std::size_t k = 0; k < n; ++k) {
        const octree::CellKey key = tree.leaves()[coarse.leaves[k].leaf];
        const octree::IndexXyz m = octree::min_corner_finest(key, depth);
        const double size = double(octree::size_finest(key, depth));
        const Eigen::Vector3d p =
            detail::rounded_to_float32(grid.to_world(coarse.leaves[k].apex_index));
        const Eigen::Vector3d q = grid.to_index(p);
        for (int a = 0; a < 3; ++a) {
            const double lo = double(m[std::size_t(a)]);
            if (!(q[a] > lo + margin && q[a] < lo + size - margin))
                r.unembedded[k] = 1;
        }
    }
    const detail::EmbeddedVertexPosition position{grid, fine.points_world,
                                                  collapsed, coarse};
    // Only the vertex collapse_embedded chose is the leaf's.
    mark_folds(collapsed.triangles, collapsed.quads, position,
               [&](std::uint32_t x) {
                   const std::uint32_t l = collapsed.leaf_of[x];
                   if (l == kNoCollapseLeaf || collapsed.leaf_vertex[l] != x)
                       return kNotCoarse;
                   return coarse.coarse_of_leaf[l];
               },
               coarse.leaves, r.folded);
    // Each leaf's cone: its rim entries (sorted by leaf) from its vertex.
    const std::vector<std::uint32_t> rim_begin = rim_offsets(collapsed, tree.leaf_count());
    const auto& P = fine.points_world;
    mark_too_far(
        grid, surface, coarse, distance,
        [&](std::size_t k, std::vector<Kernel::Triangle_3>& out) {
            const CoarseLeaf& c = coarse.leaves[k];
            const Kernel::Point_3 apex = to_cgal(c.apex_index);
            for (std::uint32_t i = rim_begin[c.leaf]; i < rim_begin[c.leaf + 1]; ++i)
                out.emplace_back(apex, to_cgal(grid.to_index(P[collapsed.rim[i][1]])),
                                 to_cgal(grid.to_index(P[collapsed.rim[i][2]])));
        },
        r.too_far);
    return r;
}

}  // namespace isoray
