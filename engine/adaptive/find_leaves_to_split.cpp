#include "engine/adaptive/find_leaves_to_split.h"

#include <Eigen/Geometry>
#include <array>

#include "engine/adaptive/detail/vertex_positions.h"
#include "engine/detail/tie_depth.h"

namespace isoray {
namespace {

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
                                   const PlaceLeafVerticesResult& coarse,
                                   const CollapseFineFacesResult& collapsed,
                                   const IndexedMesh& fine) {
    const std::size_t n = coarse.leaves.size();
    LeavesToSplit r{std::vector<std::uint8_t>(n, 0), std::vector<std::uint8_t>(n, 0)};
    const detail::PlainVertexPosition position{grid, fine.points_world,
                                               collapsed, coarse};
    // A face's vertex in a coarse leaf is that leaf's representative.
    mark_folds(collapsed.triangles, collapsed.quads, position,
               [&](std::uint32_t x) {
                   const std::uint32_t l = collapsed.leaf_of[x];
                   return l == kNoLeaf ? kNotCoarse : coarse.coarse_of_leaf[l];
               },
               coarse.leaves, r.folded);
    return r;
}

LeavesToSplit find_leaves_to_split(const OctreeGridSampler& grid,
                                   const octree::Octree& tree,
                                   const PlaceLeafVerticesResult& coarse,
                                   const CollapseEmbeddedResult& collapsed,
                                   const IndexedMesh& fine, double margin) {
    const std::size_t n = coarse.leaves.size();
    LeavesToSplit r{std::vector<std::uint8_t>(n, 0), std::vector<std::uint8_t>(n, 0)};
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
    return r;
}

}  // namespace isoray
